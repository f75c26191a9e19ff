#include "measure.hpp"

#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>

namespace bench {

namespace {

double heap_in_use() {
  const struct mallinfo2 m = mallinfo2();
  return double(m.uordblks) + double(m.hblkhd);
}

}  // namespace

struct PeakHeap::State {
  double base = 0;
  std::atomic<double> peak{0};
  std::atomic<bool> done{false};
  std::thread sampler;
};

PeakHeap::PeakHeap() : state_(new State) {
  state_->base = heap_in_use();
  state_->peak = state_->base;
  state_->sampler = std::thread([s = state_] {
    while (!s->done.load()) {
      const double now = heap_in_use();
      if (now > s->peak.load()) s->peak.store(now);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
}

double PeakHeap::stop() {
  if (!state_->done.exchange(true)) {
    state_->sampler.join();
    const double now = heap_in_use();
    if (now > state_->peak.load()) state_->peak.store(now);
  }
  return std::max(0.0, state_->peak.load() - state_->base);
}

PeakHeap::~PeakHeap() {
  stop();
  delete state_;
}

}  // namespace bench
