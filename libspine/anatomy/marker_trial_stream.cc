#include "anatomy/marker_trial_stream.h"

#include <stdexcept>
#include <utility>

namespace spine {

std::optional<int> MarkerTrialHeader::FindMarker(const std::string& name) const {
  for (int i = 0; i < num_markers(); ++i) {
    if (marker_names[i] == name) return i;
  }
  return std::nullopt;
}

MarkerTrialHeader HeaderOf(const MarkerTrial& trial) {
  MarkerTrialHeader h;
  h.source = trial.source;
  h.data_rate_Hz = trial.data_rate_Hz;
  h.camera_rate_Hz = trial.camera_rate_Hz;
  h.file_units = trial.file_units;
  h.header = trial.header;
  h.marker_names = trial.marker_names;
  h.num_frames = trial.num_frames();
  return h;
}

MarkerTrial EmptyTrial(const MarkerTrialHeader& header) {
  MarkerTrial trial;
  trial.source = header.source;
  trial.data_rate_Hz = header.data_rate_Hz;
  trial.camera_rate_Hz = header.camera_rate_Hz;
  trial.file_units = header.file_units;
  trial.header = header.header;
  trial.marker_names = header.marker_names;
  return trial;
}

namespace {

void Append(const MarkerTrialFrame& frame, MarkerTrial* trial) {
  trial->frame_numbers.push_back(frame.frame_number);
  trial->times_s.push_back(frame.time_s);
  trial->p_m.push_back(frame.p_m);
}

}  // namespace

MarkerTrial ReadWholeTrial(MarkerTrialStream& stream) {
  MarkerTrial trial = EmptyTrial(stream.header());
  if (stream.header().num_frames) {
    const auto n = static_cast<std::size_t>(*stream.header().num_frames);
    trial.frame_numbers.reserve(n);
    trial.times_s.reserve(n);
    trial.p_m.reserve(n);
  }
  for (MarkerTrialFrame frame; stream.Next(&frame);) Append(frame, &trial);
  return trial;
}

MarkerTrialMemoryStream::MarkerTrialMemoryStream(MarkerTrial trial)
    : trial_(std::move(trial)), header_(HeaderOf(trial_)) {
  const auto n = static_cast<std::size_t>(trial_.num_frames());
  if (trial_.times_s.size() != n ||
      (!trial_.frame_numbers.empty() && trial_.frame_numbers.size() != n))
    throw std::invalid_argument("MarkerTrialMemoryStream: times_s, frame_numbers and p_m differ");
  for (const auto& p : trial_.p_m) {
    if (static_cast<int>(p.size()) != trial_.num_markers())
      throw std::invalid_argument(
          "MarkerTrialMemoryStream: a frame has another number of markers than marker_names");
  }
}

bool MarkerTrialMemoryStream::Next(MarkerTrialFrame* frame) {
  if (next_ >= trial_.num_frames()) return false;
  frame->frame_number = trial_.frame_numbers.empty() ? next_ + 1 : trial_.frame_numbers[next_];
  frame->time_s = trial_.times_s[next_];
  frame->p_m = trial_.p_m[next_];
  ++next_;
  return true;
}

bool MarkerTrialLookahead::Next(MarkerTrialFrame* frame) {
  if (ahead_next_ < ahead_.num_frames()) {
    frame->frame_number = ahead_.frame_numbers[ahead_next_];
    frame->time_s = ahead_.times_s[ahead_next_];
    frame->p_m = ahead_.p_m[ahead_next_];
    if (++ahead_next_ == ahead_.num_frames()) {
      ahead_ = MarkerTrial();  // every frame given: the memory goes
      ahead_next_ = 0;
    }
    return true;
  }
  return source_.Next(frame);
}

const MarkerTrial& MarkerTrialLookahead::ReadAhead(
    int max_frames, const std::function<bool(const MarkerTrialFrame&)>& enough) {
  if (ahead_.num_frames() == 0) {
    ahead_ = EmptyTrial(source_.header());
  } else if (ahead_next_ > 0) {
    // Drop the frames Next() already gave.
    ahead_.frame_numbers.erase(ahead_.frame_numbers.begin(),
                               ahead_.frame_numbers.begin() + ahead_next_);
    ahead_.times_s.erase(ahead_.times_s.begin(), ahead_.times_s.begin() + ahead_next_);
    ahead_.p_m.erase(ahead_.p_m.begin(), ahead_.p_m.begin() + ahead_next_);
    ahead_next_ = 0;
  }
  while (ahead_.num_frames() < max_frames && source_.Next(&scratch_)) {
    Append(scratch_, &ahead_);
    if (enough(scratch_)) break;
  }
  return ahead_;
}

}  // namespace spine
