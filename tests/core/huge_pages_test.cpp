// reserve_huge: the capacity asked for, and on Linux with transparent huge pages left to madvise (or
// always), the memory behind a large vector advised for them (the "hg" flag of its mapping in
// /proc/self/smaps), before anything is written to it. A small vector gets a plain reserve.
#include "trackstation/core/huge_pages.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace ts::core {
namespace {

/// The VmFlags of the mapping that holds `address` (empty when none is found or not on Linux).
std::string vm_flags_at(const void* address) {
  std::ifstream smaps("/proc/self/smaps");
  const auto a = reinterpret_cast<std::uintptr_t>(address);
  bool inside = false;
  for (std::string line; std::getline(smaps, line);) {
    const auto dash = line.find('-');
    const auto space = line.find(' ');
    if (dash != std::string::npos && space != std::string::npos && dash < space &&
        line.find_first_not_of("0123456789abcdef") == dash) {
      const std::uintptr_t begin = std::stoull(line.substr(0, dash), nullptr, 16);
      const std::uintptr_t end = std::stoull(line.substr(dash + 1, space - dash - 1), nullptr, 16);
      inside = a >= begin && a < end;
      continue;
    }
    if (inside && line.rfind("VmFlags:", 0) == 0) return line.substr(8);
  }
  return {};
}

bool has_flag(const std::string& flags, const std::string& flag) {
  std::istringstream in(flags);
  for (std::string f; in >> f;)
    if (f == flag) return true;
  return false;
}

TEST(HugePages, ALargeReservationIsAdvisedBeforeItIsTouched) {
  std::vector<double> v;
  const std::size_t n = (std::size_t{16} << 20) / sizeof(double);  // 16 MiB
  reserve_huge(v, n);
  EXPECT_GE(v.capacity(), n);
  EXPECT_TRUE(v.empty());
  // A whole 2 MiB page in the middle of the block lies in an advised mapping where the kernel offers
  // huge pages to advice, and in a plain one where it does not (no advice is given then).
  const auto middle = reinterpret_cast<std::uintptr_t>(v.data()) + (std::size_t{8} << 20);
  const std::string flags = vm_flags_at(reinterpret_cast<const void*>(middle));
  ASSERT_FALSE(flags.empty()) << "no mapping found in /proc/self/smaps";
  EXPECT_EQ(has_flag(flags, "hg"), huge_pages_available()) << "VmFlags:" << flags;
}

TEST(HugePages, ASmallReservationIsAPlainReserveAndNeverShrinks) {
  std::vector<int> v;
  reserve_huge(v, 1000);
  EXPECT_GE(v.capacity(), 1000u);
  const std::size_t capacity = v.capacity();
  reserve_huge(v, 10);
  EXPECT_EQ(v.capacity(), capacity);
}

}  // namespace
}  // namespace ts::core
