#pragma once
// Blocks SIGINT/SIGTERM in the calling thread for the guard's lifetime, so threads started meanwhile
// (ours and libzmq's) inherit the mask and the stop signals reach the main thread.
#include <pthread.h>
#include <signal.h>

namespace cellplan::rpc {

class SignalBlock {
 public:
  SignalBlock() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, &old_);
  }
  ~SignalBlock() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  SignalBlock(const SignalBlock&) = delete;
  SignalBlock& operator=(const SignalBlock&) = delete;

 private:
  sigset_t old_;
};

}  // namespace cellplan::rpc
