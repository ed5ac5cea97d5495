// SPDX-License-Identifier: MIT
// curio-bench: the time, the measuring loop and the machine's line (apps/bench/bench_tool.hpp).
#include "bench_tool.hpp"

namespace curio_bench {

namespace {

// Busy CPU seconds of the whole machine (/proc/stat) and of this process, to tell how many
// cores OTHER processes used while a benchmark ran.
double machine_busy_s() {
  std::ifstream in("/proc/stat");
  std::string cpu;
  double v[8] = {};
  in >> cpu;
  for (double& x : v) in >> x;
  const double total = v[0] + v[1] + v[2] + v[5] + v[6] + v[7];  // all but idle, iowait
  return total / static_cast<double>(sysconf(_SC_CLK_TCK));
}
double process_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

json measured(const Options& o, const std::function<json()>& bench) {
  json result;
  for (int i = 1; i <= o.tries; ++i) {
    const auto w0 = Clock::now();
    const double b0 = machine_busy_s(), p0 = process_cpu_s();
    result = bench();
    const double wall = ms_since(w0) / 1e3;
    const double other = std::max(0.0, (machine_busy_s() - b0) - (process_cpu_s() - p0)) / wall;
    result["other_load"] = std::round(other * 100) / 100;
    result["tries"] = i;
    if (other <= o.max_other || i == o.tries) break;
    std::this_thread::sleep_for(std::chrono::seconds(10));
  }
  return result;
}

json env_line(const Options& o) {
  const curio::SourceState src = curio::source_state();
  double load = 0.0;
  getloadavg(&load, 1);
  return {
      {"bench", "env"},
      {"curio", CURIO_VERSION_STRING},
      {"commit", src.known ? src.commit : "unknown"},
      {"tree_clean", src.clean},
      {"compiler", __VERSION__},
      {"cxx_flags", CURIO_BENCH_CXX_FLAGS},
      {"eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
                    "." + std::to_string(EIGEN_MINOR_VERSION)},
      {"eigen_simd", Eigen::SimdInstructionSetsInUse()},
      {"cpu", curio::cpu_model()},
      {"nproc", std::thread::hardware_concurrency()},
      {"loadavg", load},
      {"threads", o.threads}};
}

}  // namespace curio_bench
