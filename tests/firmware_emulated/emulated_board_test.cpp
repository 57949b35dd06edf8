// The firmware on the emulated Cortex-M4 (trackstation-mps2.elf in qemu-system-arm -M mps2-an386),
// driven over a real pseudo-terminal: the paper square with `trackstation run` against
// `trackstation simulate --plant robot`, the image's options (semihosting command line) and its start
// without semihosting (defaults, real time). docs/firmware-emulated.md.
#include <fcntl.h>
#include <poll.h>
#include <sys/random.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <QDeadlineTimer>
#include <QFile>
#include <QFileInfo>
#include <QProcess>
#include <QRegularExpression>
#include <QTemporaryDir>

#include "trackstation/firmware/hal/random.hpp"
#include "trackstation/link/auth.hpp"
#include "trackstation/link/frame.hpp"
#include "trackstation/link/messages.hpp"
#include "trackstation/test_support/test_support.hpp"

namespace {

const QString kQemu = QStringLiteral(TS_QEMU_SYSTEM_ARM);
const QString kElf = QStringLiteral(TS_MPS2_ELF);

/// Why the emulated tests cannot run here, or empty.
QString missing_prerequisite() {
  if (kQemu.isEmpty() || !QFileInfo(kQemu).isExecutable())
    return "qemu-system-arm not found (Debian package qemu-system-arm; scripts/install-deps.sh installs it)";
  if (kElf.isEmpty())
    return "no firmware cross build in this build (arm-none-eabi-gcc missing or TS_BUILD_FIRMWARE=OFF)";
  if (!QFileInfo::exists(kElf))
    return "the image " + kElf + " is missing (build the target ts_firmware_cross)";
  return {};
}

#define SKIP_WITHOUT_EMULATOR()                            \
  do {                                                     \
    const QString why = missing_prerequisite();            \
    if (!why.isEmpty()) GTEST_SKIP() << why.toStdString(); \
  } while (0)

using Result = ts::test_support::ProcessResult;

Result trackstation(const QStringList& args, int timeout_ms) {
  return ts::test_support::run_process(QStringLiteral(TS_TRACKSTATION_EXE), args, timeout_ms);
}

/// 64 bits from getrandom(2) as 16 hex digits: the emulated board's boot seed (QEMU's mps2 has no RNG).
QString random_boot_seed() {
  std::uint64_t seed = 0;
  if (::getrandom(&seed, sizeof seed, 0) != static_cast<ssize_t>(sizeof seed)) return {};
  return QString::number(static_cast<qulonglong>(seed), 16).rightJustified(16, '0');
}

/// QEMU with the image: UART0 on a new pty, the semihosting command line `board_args` (none: no
/// semihosting at all) with `--boot-seed` drawn from getrandom(2) unless the args give one. Its stdout
/// and stderr (QEMU's messages and the image's) go to a file, never a pipe: a pipe nobody reads while
/// `trackstation run` runs would fill and stop the emulation.
class Emulator {
 public:
  explicit Emulator(const QStringList& board_args, bool semihosting = true)
      : log_path_(dir_.filePath("qemu.log")) {
    QStringList args{"-M", "mps2-an386", "-nographic", "-monitor", "none", "-kernel", kElf, "-serial", "pty"};
    if (semihosting) {
      QStringList board = board_args;
      if (!board.contains("--boot-seed")) board << "--boot-seed" << random_boot_seed();
      QString config = "enable=on,target=native,arg=trackstation-mps2";
      for (QString a : board) config += ",arg=" + a.replace(",", ",,");  // QEMU's escaped comma
      args << "-semihosting-config" << config;
    }
    process_.setProcessChannelMode(QProcess::MergedChannels);
    process_.setStandardOutputFile(log_path_);
    process_.start(kQemu, args);
  }
  ~Emulator() {
    if (process_.state() != QProcess::NotRunning) {
      process_.terminate();
      if (!process_.waitForFinished(10000)) {
        process_.kill();
        process_.waitForFinished();
      }
    }
  }
  /// The pty QEMU announces ("char device redirected to /dev/pts/N (label serial0)").
  std::optional<QString> pty(int timeout_ms = 30000) {
    const QRegularExpression re(QStringLiteral("char device redirected to (\\S+) \\(label serial0\\)"));
    QDeadlineTimer deadline(timeout_ms);
    while (!deadline.hasExpired()) {
      const auto m = re.match(output());
      if (m.hasMatch()) return m.captured(1);
      if (process_.state() == QProcess::NotRunning) return std::nullopt;
      process_.waitForFinished(100);
    }
    return std::nullopt;
  }
  /// Waits for QEMU to end; its exit code (-1: still running after timeout_ms).
  int wait_exit(int timeout_ms) {
    if (!process_.waitForFinished(timeout_ms)) return -1;
    return process_.exitStatus() == QProcess::NormalExit ? process_.exitCode() : -1;
  }
  /// What QEMU and the image have printed so far.
  QString output() const {
    QFile f(log_path_);
    return f.open(QIODevice::ReadOnly) ? QString::fromUtf8(f.readAll()) : QString();
  }

 private:
  QTemporaryDir dir_;
  QString log_path_;
  QProcess process_;
};

std::map<QString, std::vector<double>> read_csv(const QString& path) {
  QFile f(path);
  std::map<QString, std::vector<double>> cols;
  if (!f.open(QIODevice::ReadOnly)) return cols;
  const QStringList lines = QString::fromUtf8(f.readAll()).split('\n', Qt::SkipEmptyParts);
  if (lines.isEmpty()) return cols;
  const QStringList header = lines.front().split(',');
  for (qsizetype i = 1; i < lines.size(); ++i) {
    const QStringList v = lines[i].split(',');
    for (qsizetype c = 0; c < header.size() && c < v.size(); ++c) cols[header[c]].push_back(v[c].toDouble());
  }
  return cols;
}

TEST(EmulatedBoard, PaperSquareOverTheEmulatorsPtyTracksSimulateWithin1mm) {
  SKIP_WITHOUT_EMULATOR();
  QTemporaryDir dir;
  // --speed 20: the board clock runs 20 x the emulator's while the trajectory runs (about 5 x is what
  // the host achieves: the emulated plant's double precision is soft-float), the handshake and upload
  // in real time. The failsafe (30 s of board time, >= 1.5 s of wall clock) keeps the test about the
  // firmware and the link, not about a loaded machine's scheduling: the station's heartbeats are on
  // the wall clock, the image's failsafe on the board's (docs/firmware.md, "Heartbeats").
  Emulator qemu({"--speed", "20", "--failsafe-ms", "30000", "--initial", "0,-0.5,0"});
  const auto pty = qemu.pty();
  ASSERT_TRUE(pty.has_value()) << qemu.output().toStdString();

  const QString square = QStringLiteral(TS_RESOURCES_DIR "/trajectories/paper_square.json");
  const QString run_csv = dir.filePath("run.csv"), sim_csv = dir.filePath("sim.csv");
  const auto t0 = std::chrono::steady_clock::now();
  const Result r = trackstation(
      {"run", "--port", *pty, "--trajectory", square, "--heartbeat-hz", "100", "--csv", run_csv}, 200000);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.code, 0) << r.err.toStdString() << r.out.toStdString() << qemu.output().toStdString();
  EXPECT_TRUE(r.out.contains("Telemetry: 801 of 801 samples")) << r.out.toStdString();
  EXPECT_TRUE(r.out.contains("0 CRC errors, 0 framing errors")) << r.out.toStdString();
  std::printf("paper square on the emulated board: %.1f s of wall clock for 80 s of trajectory\n", wall_s);

  const Result s =
      trackstation({"simulate", square, "--plant", "robot", "--csv", sim_csv, "--quiet"}, 120000);
  ASSERT_EQ(s.code, 0) << s.err.toStdString();
  const auto a = read_csv(run_csv);
  const auto b = read_csv(sim_csv);
  ASSERT_EQ(a.count("t"), 1u);
  ASSERT_EQ(a.at("t").size(), 801u);
  ASSERT_EQ(b.at("t").size(), 801u);
  for (std::size_t i = 0; i < 801; ++i) ASSERT_NEAR(a.at("t")[i], b.at("t")[i], 1e-9) << "row " << i;

  // The bound: positions within 1 mm (single precision and the wire's 1 mm resolution on the
  // target against double in core). The rest within what the host backend gets (docs/firmware.md):
  // half a wire unit plus two encoder counts.
  const double count_m = 2.0 * M_PI * 0.08 / (2000.0 * 30.0);
  const std::map<QString, double> bound = {
      {"x", 0.001},
      {"y", 0.001},
      {"theta", 0.0005 + 2 * count_m / 0.4},
      {"e1", 0.0005 + 2 * count_m},
      {"e2", 0.0005 + 2 * count_m},
      {"e3", 0.0005 + 2 * count_m / 0.4},
      {"v", 0.0006},
      {"omega", 0.0006},
  };
  for (const auto& [col, limit] : bound) {
    double worst = 0;
    for (std::size_t i = 0; i < 801; ++i) worst = std::max(worst, std::abs(a.at(col)[i] - b.at(col)[i]));
    std::printf("  %-6s max |run - simulate| = %.3g (bound %.3g)\n", col.toStdString().c_str(), worst, limit);
    EXPECT_LE(worst, limit) << col.toStdString();
  }
}

TEST(EmulatedBoard, BadBoardOptionEndsTheEmulationWithStatus2AndOneLine) {
  SKIP_WITHOUT_EMULATOR();
  Emulator qemu({"--speed", "0"});
  ASSERT_EQ(qemu.wait_exit(60000), 2) << qemu.output().toStdString();
  EXPECT_TRUE(qemu.output().contains("trackstation-mps2: --speed: expected an integer 1..50, got '0'\n"))
      << qemu.output().toStdString();

  Emulator other({"--initial", "0,1"});
  ASSERT_EQ(other.wait_exit(60000), 2) << other.output().toStdString();
  EXPECT_TRUE(other.output().contains(
      "trackstation-mps2: --initial: expected X,Y,THETA (metres, metres, radians), got '0,1'"))
      << other.output().toStdString();

  Emulator seed({"--boot-seed", "12345678xyz"});
  ASSERT_EQ(seed.wait_exit(60000), 2) << seed.output().toStdString();
  EXPECT_TRUE(
      seed.output().contains("trackstation-mps2: --boot-seed: expected 1..16 hex digits, got '12345678xyz'"))
      << seed.output().toStdString();
}

/// Opens `pty` raw and, until done() or 60 s have passed, writes each of `hellos` (message, destination)
/// every 500 ms (QEMU notices that a pty was opened within a second, so the first ones may be lost) and
/// hands every frame it reads to on_frame.
void hello_until(const QString& pty, const std::vector<std::pair<ts::link::Hello, std::uint8_t>>& hellos,
                 const std::function<void(const ts::link::FrameView&)>& on_frame,
                 const std::function<bool()>& done) {
  namespace link = ts::link;
  const int fd = ::open(pty.toLocal8Bit().constData(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) return;
  termios tio{};
  ::tcgetattr(fd, &tio);
  ::cfmakeraw(&tio);
  ::tcsetattr(fd, TCSANOW, &tio);
  link::Deframer deframer;
  std::uint8_t sequence = 0;
  std::array<std::uint8_t, 256> buffer{};
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  auto last_sent = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  while (!done() && std::chrono::steady_clock::now() < end) {
    if (std::chrono::steady_clock::now() - last_sent > std::chrono::milliseconds(500)) {
      last_sent = std::chrono::steady_clock::now();
      for (const auto& [hello, to] : hellos) {
        std::array<std::uint8_t, link::kMaxWireFrameSize> wire{};
        const auto n = link::encode_message(hello, link::address::kStation, to, sequence++, wire);
        if (n && ::write(fd, wire.data(), *n) != static_cast<ssize_t>(*n)) continue;  // the next one
      }
    }
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const ssize_t r = ::read(fd, buffer.data(), buffer.size());
    if (r <= 0) continue;
    deframer.feed(std::span<const std::uint8_t>(buffer).first(static_cast<std::size_t>(r)), on_frame);
  }
  ::close(fd);
}

struct BoardHellos {
  std::optional<ts::link::Hello> bridge, robot;
};

/// A probe Hello to the bridge and to robot 0 every 500 ms on `pty` until both answered (60 s at most).
BoardHellos exchange_hellos(const QString& pty) {
  namespace link = ts::link;
  BoardHellos got;
  hello_until(
      pty, {{link::Hello{}, link::address::kBridge}, {link::Hello{}, link::address::robot(0)}},
      [&](const link::FrameView& f) {
        const auto hello = link::decode_message<link::Hello>(f);
        if (!hello || f.header.destination != link::address::kStation) return;
        if (f.header.source == link::address::kBridge) got.bridge = *hello;
        if (f.header.source == link::address::robot(0)) got.robot = *hello;
      },
      [&] { return got.bridge && got.robot; });
  return got;
}

/// Without semihosting the image boots with its defaults (its semihosting calls fault and are
/// answered by the fault handler) and the bridge answers a Hello on the pty.
TEST(EmulatedBoard, WithoutSemihostingItBootsAndTheBridgeAnswersHello) {
  SKIP_WITHOUT_EMULATOR();
  Emulator qemu({}, /*semihosting=*/false);
  const auto pty = qemu.pty();
  ASSERT_TRUE(pty.has_value()) << qemu.output().toStdString();
  const BoardHellos hellos = exchange_hellos(*pty);
  ASSERT_TRUE(hellos.bridge.has_value()) << qemu.output().toStdString();
  ASSERT_TRUE(hellos.robot.has_value()) << qemu.output().toStdString();
  EXPECT_EQ(hellos.robot->firmware_major, 0);
  EXPECT_EQ(hellos.robot->firmware_minor, 1);
  EXPECT_EQ(hellos.robot->robot_id, 0);
  EXPECT_EQ(hellos.bridge->boot_id, 0u);
  // The default seed (0): splitmix64's first word of 0.
  ts::firmware::hal::SeededRandom zero(0);
  EXPECT_EQ(hellos.robot->boot_id, ts::firmware::hal::draw_nonzero_u32(zero));
}

/// The launcher's --boot-seed is the robot's random source: its Hello carries the first non-zero u32 of
/// splitmix64 from that seed.
TEST(EmulatedBoard, TheBootSeedGivesTheRobotsBootId) {
  SKIP_WITHOUT_EMULATOR();
  Emulator qemu({"--boot-seed", "0123456789abcdef"});
  const auto pty = qemu.pty();
  ASSERT_TRUE(pty.has_value()) << qemu.output().toStdString();
  const BoardHellos hellos = exchange_hellos(*pty);
  ASSERT_TRUE(hellos.robot.has_value()) << qemu.output().toStdString();
  ts::firmware::hal::SeededRandom expected(0x0123456789abcdefull);
  const std::uint32_t boot_id = ts::firmware::hal::draw_nonzero_u32(expected);
  EXPECT_EQ(hellos.robot->boot_id, boot_id);
  ts::firmware::hal::SeededRandom zero(0);
  EXPECT_NE(boot_id, ts::firmware::hal::draw_nonzero_u32(zero));  // the seed made the difference
}

/// What robot 0 answers on `pty` to an unkeyed Hello taking it (station id `station_id`), sent every 500 ms
/// until an answer comes (60 s at most): its Hello (no key) or a NonceOffer (a key).
struct TakeAnswer {
  std::optional<ts::link::Hello> hello;
  std::optional<ts::link::NonceOffer> offer;
};
TakeAnswer take_robot(const QString& pty, std::uint32_t station_id) {
  namespace link = ts::link;
  TakeAnswer got;
  link::Hello hello;
  hello.station_id = station_id;
  hello_until(
      pty, {{hello, link::address::robot(0)}},
      [&](const link::FrameView& f) {
        if (f.header.source != link::address::robot(0) || f.header.destination != link::address::kStation)
          return;
        if (const auto h = link::decode_message<link::Hello>(f); h && !f.keyed && h->station_id == station_id)
          got.hello = h;
        if (const auto o = link::decode_message<link::NonceOffer>(f)) got.offer = o;
      },
      [&] { return got.hello || got.offer; });
  return got;
}

QString write_key_file(const QTemporaryDir& dir, const QString& name, const std::string& text) {
  const QString path = dir.filePath(name);
  QFile f(path);
  if (f.open(QIODevice::WriteOnly)) f.write(text.data(), static_cast<qint64>(text.size()));
  return path;
}

std::string key_file_text(std::uint8_t seed) {
  ts::link::LinkKey key{};
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<std::uint8_t>(seed + 11 * i);
  std::array<char, ts::link::kKeyFileSize> text{};
  EXPECT_TRUE(ts::link::format_key_file(key, text));
  return std::string(text.data(), text.size());
}

/// --key-file hands the robot its key: an unkeyed Hello taking it is answered with a NonceOffer (for that
/// station, non-zero); without the option the same Hello gets the robot's Hello.
TEST(EmulatedBoard, AKeyFileMakesTheRobotAnswerHelloWithANonceOffer) {
  SKIP_WITHOUT_EMULATOR();
  QTemporaryDir dir;
  const QString key = write_key_file(dir, "robot-0.key", key_file_text(5));
  Emulator keyed({"--key-file", key});
  const auto pty = keyed.pty();
  ASSERT_TRUE(pty.has_value()) << keyed.output().toStdString();
  const TakeAnswer a = take_robot(*pty, 0x5EED00E5u);
  ASSERT_TRUE(a.offer.has_value()) << keyed.output().toStdString();
  EXPECT_FALSE(a.hello.has_value());
  EXPECT_EQ(a.offer->station_id, 0x5EED00E5u);
  EXPECT_NE(a.offer->nonce, 0u);

  Emulator unkeyed({});
  const auto pty2 = unkeyed.pty();
  ASSERT_TRUE(pty2.has_value()) << unkeyed.output().toStdString();
  const TakeAnswer b = take_robot(*pty2, 0x5EED00E5u);
  EXPECT_TRUE(b.hello.has_value()) << unkeyed.output().toStdString();
  EXPECT_FALSE(b.offer.has_value());
}

TEST(EmulatedBoard, ABadKeyFileEndsTheEmulationWithStatus2NamingFileLineAndColumn) {
  SKIP_WITHOUT_EMULATOR();
  QTemporaryDir dir;
  std::string text = key_file_text(6);
  text[20 + 3] = 'F';  // the fourth hex digit, upper case
  const QString bad = write_key_file(dir, "bad.key", text);
  Emulator malformed({"--key-file", bad});
  ASSERT_EQ(malformed.wait_exit(60000), 2) << malformed.output().toStdString();
  EXPECT_TRUE(malformed.output().contains(
      "trackstation-mps2: --key-file " + bad +
      ": line 1, column 24: not a key file: not a lowercase hex digit (0-9, a-f)\n"))
      << malformed.output().toStdString();

  const QString missing = dir.filePath("missing.key");
  Emulator absent({"--key-file", missing});
  ASSERT_EQ(absent.wait_exit(60000), 2) << absent.output().toStdString();
  EXPECT_TRUE(absent.output().contains("trackstation-mps2: --key-file " + missing + ": cannot read it"))
      << absent.output().toStdString();
}

}  // namespace
