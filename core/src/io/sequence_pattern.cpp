// Data set patterns (rave/io/sequence_pattern.hpp).
#include "rave/io/sequence_pattern.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <filesystem>

#include "json_fields.hpp"
#include "rave/error.hpp"
#include "rave/io/nuscenes.hpp"
#include "rave/io/radarscenes.hpp"

namespace rave::io {

namespace {

bool has_wildcard(std::string_view s) { return s.find_first_of("*?[") != std::string_view::npos; }

bool matches(const std::string& glob, const std::string& name) {
  return fnmatch(glob.c_str(), name.c_str(), 0) == 0;
}

std::vector<std::filesystem::path> radarscenes_sequences(const std::filesystem::path& glob_path) {
  const std::filesystem::path parent =
      glob_path.parent_path().empty() ? "." : glob_path.parent_path();
  const std::string glob = glob_path.filename().string();
  if (!has_wildcard(glob)) return {glob_path};
  std::vector<std::filesystem::path> found;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(parent, error)) {
    if (entry.is_directory() && matches(glob, entry.path().filename().string()) &&
        std::filesystem::exists(entry.path() / "radar_data.h5")) {
      found.push_back(entry.path());
    }
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
    return natural_less(a.filename().string(), b.filename().string());
  });
  return found;
}

std::vector<ExpandedSequence> expand_radarscenes(std::string_view pattern) {
  const RadarScenesSpec spec = parse_radarscenes_spec(pattern);
  std::vector<ExpandedSequence> out;
  for (const auto& sequence : radarscenes_sequences(spec.sequence)) {
    const std::string base = std::string(kRadarScenesPrefix) + sequence.string();
    const std::string name = sequence.filename().string();
    if (spec.radar.empty()) {
      out.push_back({name, base});
      continue;
    }
    const std::filesystem::path sensors_file = find_radarscenes_sensors(sequence);
    for (const RadarScenesSensor& s :
         parse_radarscenes_sensors(json::read_bytes(sensors_file), sensors_file.string())) {
      if (matches(spec.radar, s.mounting.name)) {
        out.push_back({name + "/" + s.mounting.name, base + ":" + s.mounting.name});
      }
    }
  }
  return out;
}

std::vector<ExpandedSequence> expand_nuscenes(std::string_view pattern) {
  // The channel part is a glob here, so it is not checked as a channel name.
  const std::string_view rest = pattern.substr(kNuScenesPrefix.size());
  const std::size_t first = rest.find(':');
  const std::size_t second = first == std::string_view::npos ? first : rest.find(':', first + 1);
  if (first == std::string_view::npos || first == 0) {
    throw InputError(std::string(pattern) +
                     ": expected nuscenes:DATAROOT:SCENE_GLOB[:CHANNEL_GLOB]");
  }
  const std::filesystem::path dataroot = std::string(rest.substr(0, first));
  const std::string scene_glob(rest.substr(
      first + 1, second == std::string_view::npos ? std::string_view::npos : second - first - 1));
  const std::string channel_glob =
      second == std::string_view::npos ? "" : std::string(rest.substr(second + 1));
  std::vector<std::string> scenes = nuscenes_scene_names(dataroot);
  std::sort(scenes.begin(), scenes.end());
  scenes.erase(std::unique(scenes.begin(), scenes.end()), scenes.end());
  const char* channels[] = {"RADAR_FRONT", "RADAR_FRONT_LEFT", "RADAR_FRONT_RIGHT",
                            "RADAR_BACK_LEFT", "RADAR_BACK_RIGHT"};
  std::vector<ExpandedSequence> out;
  for (const std::string& scene : scenes) {
    if (!matches(scene_glob, scene)) continue;
    const std::string base = std::string(kNuScenesPrefix) + dataroot.string() + ":" + scene;
    if (channel_glob.empty()) {
      out.push_back({scene, base});
      continue;
    }
    for (const char* channel : channels) {
      const std::string short_name = nuscenes_radar_name(channel);
      if (matches(channel_glob, channel) || matches(channel_glob, short_name)) {
        out.push_back({scene + "/" + short_name, base + ":" + channel});
      }
    }
  }
  return out;
}

}  // namespace

bool natural_less(std::string_view a, std::string_view b) {
  std::size_t i = 0, j = 0;
  const auto digit = [](char c) { return c >= '0' && c <= '9'; };
  while (i < a.size() && j < b.size()) {
    if (digit(a[i]) && digit(b[j])) {
      std::size_t ie = i, je = j;
      while (ie < a.size() && digit(a[ie])) ++ie;
      while (je < b.size() && digit(b[je])) ++je;
      std::string_view na = a.substr(i, ie - i), nb = b.substr(j, je - j);
      while (na.size() > 1 && na[0] == '0') na.remove_prefix(1);
      while (nb.size() > 1 && nb[0] == '0') nb.remove_prefix(1);
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j || (a.size() - i == b.size() - j && a < b);
}

bool is_sequence_pattern(std::string_view spec) {
  return (is_radarscenes_spec(spec) || is_nuscenes_spec(spec)) && has_wildcard(spec);
}

std::vector<ExpandedSequence> expand_sequence_pattern(std::string_view pattern) {
  std::vector<ExpandedSequence> out;
  if (is_radarscenes_spec(pattern)) {
    out = expand_radarscenes(pattern);
  } else if (is_nuscenes_spec(pattern)) {
    out = expand_nuscenes(pattern);
  } else if (has_wildcard(pattern)) {
    throw InputError(std::string(pattern) +
                     ": expected a radarscenes: or nuscenes: pattern, found "
                     "wildcards in another kind of source");
  } else {
    out.push_back(
        {std::filesystem::path(std::string(pattern)).filename().string(), std::string(pattern)});
  }
  if (out.empty())
    throw InputError(std::string(pattern) +
                     ": expected the pattern to match sequences, found none");
  return out;
}

}  // namespace rave::io
