// rave/io/sequence_pattern.hpp - a whole data set as a list of sequences.
//
// A pattern is a source spec with shell wildcards (`*`, `?`, `[...]`, fnmatch) in its sequence or
// scene part and its radar part:
//   radarscenes:DIR/sequence_*:radar*    every sequence folder of a RadarScenes download (those
//                                         holding radar_data.h5) x every radar of sensors.json
//   radarscenes:DIR/sequence_*           every sequence as a rig
//   nuscenes:DATAROOT:scene-*:RADAR_*    every scene of the data root's version folders x every
//                                         radar channel (matched against RADAR_FRONT ... and
//                                         front, left, right, rear_left, rear_right)
//   nuscenes:DATAROOT:scene-*            every scene as a rig
// expand_sequence_pattern() lists the concrete sources in a stable order: sequences in natural
// order of their names (sequence_2 before sequence_10), scenes by name, radars in the data set's
// order. Each gets a readable name ("sequence_108/radar3", "scene-0061/front") for result tables.
// A spec without wildcards expands to itself. A pattern that matches nothing is an InputError.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace rave::io {

struct ExpandedSequence {
  std::string name;    // readable, unique within one expansion
  std::string source;  // a spec open_source() or read_rig() reads
};

bool is_sequence_pattern(std::string_view spec);
std::vector<ExpandedSequence> expand_sequence_pattern(std::string_view pattern);

// "sequence_2" < "sequence_10": digit runs compare by value.
bool natural_less(std::string_view a, std::string_view b);

}  // namespace rave::io
