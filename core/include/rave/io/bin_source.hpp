// rave/io/bin_source.hpp - View-of-Delft / KITTI-style radar point files.
//
// A `.bin` file is one scan: N x 7 little-endian float32 rows
//   x, y, z [m], RCS [dBsm], v_r [m/s], v_r_compensated [m/s], time [s]
// (the View-of-Delft radar format). doppler = v_r; RCS is not an SNR, so the SNR gate does not
// apply; the per-point `time` column is ignored.
//
// A folder of .bin files is a sequence, in file-name order (VoD and KITTI name frames 00000.bin,
// 00001.bin, ...). Stamps: from `timestamps.txt` in the folder, or else in its parent folder,
// holding one stamp in seconds per line, in the same order and as many as there are .bin files;
// without one, scan k has stamp k / 10 Hz (VoD's radar rate) and notes() says so.
//
// Ground truth: SourceOptions::truth (a truth CSV) when given. Otherwise it is derived from the
// data itself: v_r - v_r_compensated is each point's radial component of the radar's own motion,
// -(p/|p|) . v, so a least-squares fit over a scan's points gives v (in 2-D when every z is 0).
// A scan whose points do not determine v (fewer than 3, or degenerate directions) gets no row.
#pragma once

#include <filesystem>
#include <memory>

#include "rave/io/scan_source.hpp"

namespace rave::io {

// `path` is one .bin file or a folder of them.
std::unique_ptr<ScanSource> open_radar_bin(const std::filesystem::path& path,
                                           const SourceOptions& options);

// True when `folder` holds at least one .bin file.
bool is_radar_bin_folder(const std::filesystem::path& folder);

}  // namespace rave::io
