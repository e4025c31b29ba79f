#include "sim/core/cancel.h"

#include <atomic>

namespace sepsim::sim {
namespace {

std::atomic<bool> cancel_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

}  // namespace

void RequestCancel() { cancel_requested.store(true, std::memory_order_relaxed); }
void ClearCancel() { cancel_requested.store(false, std::memory_order_relaxed); }
bool CancelRequested() { return cancel_requested.load(std::memory_order_relaxed); }

}  // namespace sepsim::sim
