// This process's or a finished child's resource use from getrusage / wait4: CPU seconds (user +
// system) and peak resident memory, for the figures stages and benchmarks record.
#pragma once

#include <sys/resource.h>

namespace g2p {

inline double CpuSeconds(const rusage& u) {
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

inline double PeakRssMegabytes(const rusage& u) {
  return u.ru_maxrss / 1024.0;  // Linux reports kilobytes
}

inline rusage SelfUsage() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u;
}

}  // namespace g2p
