#include "memory.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace innik::cli {
namespace {

double meminfo_available() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit) {
    if (key == "MemAvailable:") return kb * 1024;
  }
  const long pages = ::sysconf(_SC_AVPHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? double(pages) * double(page) : 0;
}

double cgroup_limit() {
  std::ifstream in("/sys/fs/cgroup/memory.max");
  std::string text;
  if (!(in >> text) || text == "max") return 0;
  try {
    return std::stod(text);
  } catch (const std::exception&) {
    return 0;
  }
}

std::string gigabytes(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g GB", bytes / 1e9);
  return buf;
}

}  // namespace

double memory_available_bytes() {
  double best = std::numeric_limits<double>::infinity();
  if (const double m = meminfo_available(); m > 0) best = std::min(best, m);
  rlimit as{};
  if (::getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) {
    best = std::min(best, double(as.rlim_cur));
  }
  if (const double c = cgroup_limit(); c > 0) best = std::min(best, c);
  return best == std::numeric_limits<double>::infinity() ? 0 : best;
}

void check_memory(const std::string& what, double bytes) {
  const double available = memory_available_bytes();
  if (available > 0 && bytes > available) {
    throw std::invalid_argument(what + " needs about " + gigabytes(bytes) + " of memory, " +
                                gigabytes(available) + " available");
  }
}

double dataset_bytes(std::int64_t samples, int dof, int pose_dim) {
  return double(samples) * double(dof + pose_dim) * (sizeof(double) + sizeof(float));
}

}  // namespace innik::cli
