#pragma once
// Shared helpers for the formats tests.

#include <gtest/gtest.h>

#include <QDir>
#include <QFile>
#include <QTemporaryDir>

#include <functional>
#include <string>

#include "trackstation/formats/errors.hpp"

namespace ts::formats::test {

inline const std::string kResources = TS_RESOURCES_DIR;

/// Runs f, which must throw FormatError; returns it (or fails the test).
inline FormatError expect_format_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const FormatError& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected FormatError, got another exception: " << e.what();
    return FormatError("", "", "");
  }
  ADD_FAILURE() << "expected FormatError, nothing was thrown";
  return FormatError("", "", "");
}

inline bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

#define EXPECT_ERROR_AT(error, where_, reason_substring)                          \
  do {                                                                            \
    const ::ts::formats::FormatError& e_ = (error);                               \
    EXPECT_EQ(e_.where(), (where_)) << e_.what();                                 \
    EXPECT_TRUE(::ts::formats::test::contains(e_.reason(), (reason_substring)))   \
        << "reason '" << e_.reason() << "' lacks '" << (reason_substring) << "'"; \
  } while (0)

/// Writes text to name inside dir; returns the full path.
inline std::string write_file(const QTemporaryDir& dir, const std::string& name, const std::string& text) {
  const QString path = dir.filePath(QString::fromStdString(name));
  QFile file(path);
  if (!file.open(QIODevice::WriteOnly | QIODevice::Truncate)) {
    ADD_FAILURE() << "cannot write " << path.toStdString();
    return {};
  }
  file.write(text.data(), static_cast<qint64>(text.size()));
  return path.toStdString();
}

}  // namespace ts::formats::test
