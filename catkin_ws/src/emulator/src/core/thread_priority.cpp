#include "emulator/thread_priority.hpp"

#include <pthread.h>
#include <sched.h>

#include <cstring>

namespace emu {

bool run_at_fifo_priority(int priority, std::string& why) {
  sched_param p{};
  p.sched_priority = priority;
  const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  if (err != 0) why = std::strerror(err);
  return err == 0;
}

void run_at_normal_priority() {
  int policy = 0;
  sched_param p{};
  if (pthread_getschedparam(pthread_self(), &policy, &p) != 0 || policy == SCHED_OTHER) return;
  p.sched_priority = 0;
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &p);
}

}  // namespace emu
