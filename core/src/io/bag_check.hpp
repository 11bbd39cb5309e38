// bag_check.hpp - the structure of a ROS 1 bag, checked before librosbag reads it.
//
// librosbag trusts the lengths and offsets stored in a bag. On a damaged or truncated file it
// reads past its buffers (ros::Header::parse takes a field's length from the file without
// comparing it with the header's), follows offsets into the middle of records, dereferences
// connections the index never declared, or sizes a message's vector from a corrupt length before
// reading it; none of that is an exception that the reader could turn into a message.
// check_bag_structure() therefore walks, with bounds checks, everything that rosbag::Bag::open()
// and the reader's later rosbag::View iteration and instantiate() read, in the same order:
//
//   - the version line `#ROSBAG V2.0` and the file header record (index_pos, conn_count,
//     chunk_count; unindexed and encrypted bags are refused);
//   - at index_pos: conn_count connection records, then chunk_count chunk-info records;
//   - for each chunk info: the chunk record at chunk_pos and the index records that follow it
//     (one per connection the chunk info lists, each entry a valid time and an offset);
//   - each chunk's data decompressed (none, bz2, lz4) to exactly its declared size, every record
//     inside it, and every index entry pointing at the start of a message record there;
//   - the length fields of each indexed sensor_msgs/PointCloud2 message (its fields and data
//     vectors), the only message type rave reads that holds vectors.
//
// Anything else throws InputError naming the file, the byte (in the file, or in a chunk's
// decompressed data) and what was expected there. A bag that passes is one librosbag can read
// without touching memory outside what it allocated. Format: http://wiki.ros.org/Bags/Format/2.0
// (little-endian, as librosbag assumes).
//
// The cost is one extra pass over the file, decompressing every chunk once more.
#pragma once

#include <filesystem>

namespace rave::io {

void check_bag_structure(const std::filesystem::path& file);

}  // namespace rave::io
