#include "trackstation/formats/controller_file.hpp"

#include <stdexcept>

#include "trackstation/formats/json_reader.hpp"
#include "trackstation/formats/json_writer.hpp"

namespace ts::formats {

ControllerFile parse_controller_json(const std::string& json_text, const std::string& path) {
  const QJsonObject root_object = detail::parse_json_object(QByteArray::fromStdString(json_text), path);
  const detail::JsonObject root(root_object, "$", &path);
  detail::check_format_and_version(root, kControllerFormat, kControllerVersion, "controller file");
  root.allow_only({"format", "version", "controller", "parameters", "note"});
  ControllerFile f;
  f.controller = root.string("controller");
  if (!core::find_controller(f.controller)) {
    std::string names;
    for (const std::string& n : core::controller_names()) names += (names.empty() ? "" : ", ") + n;
    root.fail("controller", "unknown controller '" + f.controller + "' (known: " + names + ")");
  }
  if (root.has("parameters")) {
    const detail::JsonObject params = root.object("parameters");
    const QJsonObject raw = root_object.value("parameters").toObject();
    for (const QString& key : raw.keys()) f.parameters[key.toStdString()] = params.number(key.toStdString());
    try {
      (void)core::resolved_parameters(f.controller, f.parameters);
    } catch (const std::invalid_argument& e) {
      root.fail("parameters", e.what());
    }
  }
  if (const auto note = root.optional_string("note")) f.note = *note;
  return f;
}

ControllerFile load_controller_file(const std::string& path) {
  return parse_controller_json(detail::read_file_bytes(path).toStdString(), path);
}

std::string controller_to_json(const ControllerFile& file) {
  JsonWriter j;
  j.begin_object();
  j.key("format").value(kControllerFormat);
  j.key("version").value(kControllerVersion);
  j.key("controller").value(file.controller);
  j.key("parameters").begin_object();
  const auto info = core::find_controller(file.controller);
  if (info) {
    for (const core::ControllerParameterSpec& s : info->parameters) {
      const auto it = file.parameters.find(s.name);
      if (it != file.parameters.end()) j.key(it->first).value(it->second);
    }
  }
  j.end_object();
  if (!file.note.empty()) j.key("note").value(file.note);
  j.end_object();
  return j.str();
}

}  // namespace ts::formats
