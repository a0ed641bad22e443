#pragma once

#include <string>
#include <vector>

#include <facetrack/trackers/pipeline.h>

namespace facetrack {

// The stage flags (--optical_flow, --grid_step_px, --fx, ...) as
// PipelineOptions, checked; false with a message naming the flag.
bool PipelineOptionsFromFlags(PipelineOptions* options, std::string* error);

// The animation units the flags track (--eyebrows, --mouth), in the CSV's
// column order (tools/common/csv.h).
std::vector<std::string> TrackedUnitsFromFlags();

}  // namespace facetrack
