#include "common/hdf5_deadline.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <iterator>
#include <optional>

#include "cdmp/io/trajectory_io.hpp"
#include "common/sanitizers.hpp"

namespace cdmp::cli {

namespace {
// The messages of an Hdf5Deadline, formatted before the handlers are set: a handler may only
// write(2) and _exit(2).
char deadline_message[1024];
std::size_t deadline_length = 0;
char crash_message[1024];
std::size_t crash_length = 0;
std::atomic<int> guard_exit_status{1};
struct sigaction previous_alarm {};

// The signals of a fault inside libhdf5 on a corrupted file (fuzz/known-libhdf5/). Not caught in a
// sanitizer build, whose own handler reports where the fault is.
#ifdef CDMP_SANITIZED
constexpr int kFaultSignals[] = {0};
constexpr bool kCatchFaults = false;
#else
constexpr int kFaultSignals[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL};
constexpr bool kCatchFaults = true;
#endif
struct sigaction previous_fault[std::size(kFaultSignals)]{};

extern "C" void on_hdf5_deadline(int) {
  const ssize_t written = ::write(STDERR_FILENO, deadline_message, deadline_length);
  static_cast<void>(written);
  ::_exit(guard_exit_status.load());
}

// The thread that reads: a fault in another one (a cdmp-fit worker) is not the library's.
std::atomic<long> guarded_thread{0};
// While a Pause is alive: the reading thread runs cdmp's own work, whose faults are not the
// library's. A flag rather than a change of the handlers: there is a pause per demo, and this
// costs no system call.
std::atomic<bool> faults_paused{false};
// An Hdf5Deadline is alive: only then is the alarm timer this class's to stop and restart.
std::atomic<bool> deadline_armed{false};

extern "C" void on_hdf5_fault(int signal) {
  // SA_RESETHAND has restored the default action: the signal raised again (delivered when the
  // handler returns; a real fault would also recur) ends the process as without this handler.
  if (faults_paused.load() || ::syscall(SYS_gettid) != guarded_thread.load()) {
    ::raise(signal);
    return;
  }
  const ssize_t written = ::write(STDERR_FILENO, crash_message, crash_length);
  static_cast<void>(written);
  ::_exit(guard_exit_status.load());
}

void catch_faults() {
  if (!kCatchFaults) return;
  guarded_thread.store(::syscall(SYS_gettid));
  faults_paused.store(false);
  struct sigaction action {};
  action.sa_handler = on_hdf5_fault;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;  // a fault in the handler itself ends the process as usual
  for (std::size_t k = 0; k < std::size(kFaultSignals); ++k) {
    ::sigaction(kFaultSignals[k], &action, &previous_fault[k]);
  }
}

void release_faults() {
  if (!kCatchFaults) return;
  for (std::size_t k = 0; k < std::size(kFaultSignals); ++k) {
    ::sigaction(kFaultSignals[k], &previous_fault[k], nullptr);
  }
}
}  // namespace

Hdf5Deadline::Hdf5Deadline(const std::string& name, unsigned seconds) {
  const std::string text = fmt::format(
      "{}: error: {}: the HDF5 library did not finish reading this file in {} s (a corrupted "
      "file?)\n",
      program_invocation_short_name, name, seconds);
  deadline_length = std::min(text.size(), sizeof deadline_message);
  std::memcpy(deadline_message, text.data(), deadline_length);
  const std::string crash =
      fmt::format("{}: error: {}: the HDF5 library crashed reading this file (a corrupted file?)\n",
                  program_invocation_short_name, name);
  crash_length = std::min(crash.size(), sizeof crash_message);
  std::memcpy(crash_message, crash.data(), crash_length);
  struct sigaction action {};
  action.sa_handler = on_hdf5_deadline;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGALRM, &action, &previous_alarm);
  catch_faults();
  deadline_armed.store(true);
  ::alarm(seconds);
}

void Hdf5Deadline::set_exit_status(int status) { guard_exit_status.store(status); }

Hdf5Deadline::~Hdf5Deadline() {
  deadline_armed.store(false);
  ::alarm(0);
  ::sigaction(SIGALRM, &previous_alarm, nullptr);
  release_faults();
}

Hdf5Deadline::Pause::Pause() : left_(deadline_armed.load() ? ::alarm(0) : 0) {
  if (left_ > 0) faults_paused.store(true);  // a fault in the caller's work is not the library's
}

Hdf5Deadline::Pause::~Pause() {
  // alarm(0) gave the whole seconds that were left: at least 1 while an alarm was pending, 0 when
  // none was (then none is set).
  if (left_ > 0) {
    faults_paused.store(false);
    ::alarm(left_);
  }
}

unsigned Hdf5Deadline::seconds_for(std::uintmax_t bytes) {
  constexpr std::uintmax_t kBytesPerSecond = 10'000'000;
  return static_cast<unsigned>(std::min<std::uintmax_t>(30 + bytes / kBytesPerSecond, 1u << 30));
}

namespace {
// The watch install_hdf5_deadline puts in place: the reading thread's begin/pause/resume/end
// nest as a stack, one read at a time.
class DeadlineWatch final : public io::Hdf5ReadWatch {
 public:
  void begin(const std::string& name, std::uintmax_t bytes) override {
    deadline_.emplace(name, Hdf5Deadline::seconds_for(bytes));
  }
  void end() noexcept override { deadline_.reset(); }
  void pause() noexcept override { pause_.emplace(); }
  void resume() noexcept override { pause_.reset(); }

 private:
  std::optional<Hdf5Deadline> deadline_;
  std::optional<Hdf5Deadline::Pause> pause_;
};
}  // namespace

void install_hdf5_deadline(int failure_status) {
  static DeadlineWatch watch;
  Hdf5Deadline::set_exit_status(failure_status);
  io::set_hdf5_read_watch(&watch);
}

}  // namespace cdmp::cli
