#include "gateway/client/cli/plan_progress.h"

#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <string>

namespace cellplan::client::cli {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Progress::Progress() : tty_(isatty(STDERR_FILENO)), t0_(std::chrono::steady_clock::now()) {}

void Progress::On(const v1::PlanEvent& e) {
  switch (e.event_case()) {
    case v1::PlanEvent::kAccepted:
      Log("accepted: " + std::to_string(e.accepted().workpieces()) + " workpieces");
      break;
    case v1::PlanEvent::kIkDone: {
      const auto& w = e.ik_done().workpiece();
      ++ik_;
      if (!tty_)
        Log("ik: " + w.id() + ": " + std::to_string(w.grasp_size()) + " grasp, " +
            std::to_string(w.putaway_size()) + " put-down configurations" +
            (w.feasible() ? "" : " - unreachable: " + w.reason()));
      Bar();
      break;
    }
    case v1::PlanEvent::kSequence: {
      const auto& s = e.sequence();
      char buf[160];
      std::snprintf(buf, sizeof buf, "sequence (round %u): %d picks, %.3f s straight motion, %s%s",
                    s.round(), s.order_size(), s.sequence_motion_time_s(), s.solver().c_str(),
                    s.proven_optimal() ? " (optimal)" : "");
      Log(buf);
      break;
    }
    case v1::PlanEvent::kSegment: {
      const auto& s = e.segment();
      segments_ = s.index() + 1;
      count_ = s.count();
      if (!tty_) {
        char buf[200];
        if (s.kind() != v1::SEGMENT_KIND_TRANSFER) {
          // A pick's straight tool move: its kind says more than "grasp:X -> grasp:X".
          std::string kind = v1::SegmentKind_Name(s.kind()).substr(sizeof("SEGMENT_KIND_") - 1);
          for (char& c : kind) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
          std::snprintf(buf, sizeof buf, "segment %u/%u: %s at %s (%s, %.3f s)", s.index() + 1,
                        s.count(), kind.c_str(), s.to().c_str(), s.segment().planner().c_str(),
                        s.segment().duration_s());
        } else {
          std::snprintf(buf, sizeof buf, "segment %u/%u: %s -> %s (%s, %.3f s)", s.index() + 1,
                        s.count(), s.from().c_str(), s.to().c_str(),
                        s.segment().planner().c_str(), s.segment().duration_s());
        }
        Log(buf);
      }
      Bar();
      break;
    }
    case v1::PlanEvent::kSummary: Done(); break;
    default: break;
  }
}

void Progress::Done() {
  if (tty_ && bar_shown_) std::fprintf(stderr, "\n");
  bar_shown_ = false;
}

void Progress::Log(const std::string& line) {
  if (tty_ && bar_shown_) std::fprintf(stderr, "\r\033[K");
  std::fprintf(stderr, "[cellplan %7.3f s] %s\n", SecondsSince(t0_), line.c_str());
  bar_shown_ = false;
  Bar();
}

void Progress::Bar() {
  if (!tty_ || count_ == 0) return;
  const int width = 30;
  const int filled = static_cast<int>(width * double(segments_) / count_);
  std::string bar(filled, '#');
  bar.resize(width, '.');
  std::fprintf(stderr, "\r\033[K[%s] segments %u/%u  %.2f s", bar.c_str(), segments_, count_,
               SecondsSince(t0_));
  std::fflush(stderr);
  bar_shown_ = true;
}

}  // namespace cellplan::client::cli
