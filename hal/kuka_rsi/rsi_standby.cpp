// The standby thread (settings.standby_reply): when a telegram is still unread in the socket
// standby_after_us after the kernel received it, the RSI thread is not running - on this VM a
// vCPU stops for ~100 ms under load, SCHED_FIFO or not - and the robot would count a late reply
// for every cycle of it. The standby, on another CPU, then takes the socket (socket_owner),
// reads what is queued and answers the newest telegram through the RSI thread's own answer()
// in standby mode: the last command again (a hold; Stop as last sent), counters, pose history,
// link-loss clock and cycle log updated as for any reply. It leaves a new session, a link coming
// back, and the handler to the RSI thread. Same real-time rules: no allocation, no logging, no
// lock (the socket_owner try-lock is never waited on).
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>

#include <cstring>
#include <ctime>

#include "hal/kuka_rsi/rsi_driver_impl.h"

namespace pelletcell::rsi {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

void sleep_until(std::int64_t t_ns) {
  const timespec ts{static_cast<time_t>(t_ns / kNsPerS), static_cast<long>(t_ns % kNsPerS)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

[[gnu::noinline]] void prefault_stack() {
  constexpr std::size_t kBytes = 128 * 1024;
  [[maybe_unused]] volatile char stack[kBytes];
  for (std::size_t i = 0; i < kBytes; i += 4096) stack[i] = 0;
}

}  // namespace

// The kernel's receipt (CLOCK_MONOTONIC) of the oldest datagram in the socket, left there; -1
// when the socket is empty. Unstamped: now.
std::int64_t RsiDriver::Impl::peek_oldest_receipt() {
  char byte = 0;
  iovec iov{&byte, 1};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
  msghdr message{};
  message.msg_iov = &iov;
  message.msg_iovlen = 1;
  message.msg_control = control;
  message.msg_controllen = sizeof(control);
  if (recvmsg(fd, &message, MSG_PEEK | MSG_DONTWAIT) < 0) return -1;
  const std::int64_t now = monotonic_ns();
  for (cmsghdr* c = CMSG_FIRSTHDR(&message); c != nullptr; c = CMSG_NXTHDR(&message, c)) {
    if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SCM_TIMESTAMPNS) continue;
    timespec stamp{};
    std::memcpy(&stamp, CMSG_DATA(c), sizeof(stamp));
    const std::int64_t age = realtime_ns() - (static_cast<std::int64_t>(stamp.tv_sec) * kNsPerS + stamp.tv_nsec);
    if (age >= 0 && age < kNsPerS) return now - age;
  }
  return now;
}

void RsiDriver::Impl::standby_loop() {
  pthread_setname_np(pthread_self(), "rsi-standby");  // for ps -L / top -H and the pinning test
  // mlockall is the process's: the RSI thread has done it.
  if (settings.standby_cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(settings.standby_cpu, &set);
    standby_affinity_errno.store(pthread_setaffinity_np(pthread_self(), sizeof(set), &set));
  }
  if (settings.realtime) {
    sched_param param{};
    param.sched_priority = settings.realtime_priority;
    int policy = 0;
    standby_realtime_ok.store(pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0 &&
                              pthread_getschedparam(pthread_self(), &policy, &param) == 0 && policy == SCHED_FIFO);
  }
  prefault_stack();
  if (settings.on_standby_thread_start) settings.on_standby_thread_start();
  standby_ready.store(true);
  const std::int64_t after_ns = std::int64_t{settings.standby_after_us} * 1000;
  const std::int64_t recheck_ns = 100'000;
  while (running.load(std::memory_order_relaxed)) {
    pollfd pfd{fd, POLLIN, 0};
    if (poll(&pfd, 1, settings.cycle_ms) <= 0) continue;
    const std::int64_t t_rx = peek_oldest_receipt();
    const std::int64_t now = monotonic_ns();
    if (t_rx < 0) {  // read meanwhile
      sleep_until(now + recheck_ns);
      continue;
    }
    if (now < t_rx + after_ns) {  // the RSI thread has until then; usually it reads it long before
      sleep_until(t_rx + after_ns);
      continue;
    }
    const RsiState current = state.load(std::memory_order_relaxed);
    if (current != RsiState::active && current != RsiState::faulted) {
      sleep_until(now + 10 * recheck_ns);  // no session to stand in for: the RSI thread's telegram
      continue;
    }
    if (!acquire_socket(kStandby)) {  // the RSI thread has it now
      sleep_until(now + recheck_ns);
      continue;
    }
    drain_and_answer(true);
    release_socket();
  }
}

}  // namespace pelletcell::rsi
