#pragma once
/// Pose topics of ROS 1 bags (format 2.0), read into a TrajectoryTable without ROS.
///
/// Layout (wiki.ros.org/Bags/Format/2.0): the magic line "#ROSBAG V2.0\n", then records of
/// `u32 header_len, header, u32 data_len, data`; a header is a list of `u32 len, "name=value"`
/// fields, `op` giving the record type (0x03 bag header, 0x05 chunk, 0x07 connection, 0x02
/// message data, 0x04 index, 0x06 chunk info). Messages live inside chunks; a connection
/// record's data holds the connection header (`topic`, `type`, ...). Only chunks stored without
/// compression are read ("none"); bz2 or lz4 chunks are an error naming the chunk's byte
/// offset (re-write such a bag with `rosbag decompress`).
///
/// Message types read (ROS serialization, little-endian; a string is u32 length + bytes):
///   geometry_msgs/PoseStamped               header, pose
///   geometry_msgs/PoseWithCovarianceStamped header, pose (covariance ignored)
///   nav_msgs/Odometry                       header, child_frame_id, pose (rest ignored)
///   geometry_msgs/TransformStamped          header, child_frame_id, translation, rotation
/// with header = u32 seq, u32 sec, u32 nsec, frame_id and pose = 3 f64 position, 4 f64
/// quaternion x y z w. Stamps are the header stamps: stamps_ns = sec * 1e9 + nsec exactly,
/// stamps_s = sec + nsec * 1e-9 (as evo reads them). Rows are in the order of the records'
/// receive times (rosbag's read_messages order), ties in file order. Quaternions are
/// normalized as for TUM files (a zero norm or a non-finite value is an error naming the stamp).

#include <cstddef>
#include <string>
#include <vector>

#include "core/logger.hpp"
#include "io/trajectory_io.hpp"

namespace fieldslam::io {

/// One topic of a bag.
struct BagTopic {
  std::string name;          ///< Topic name as recorded.
  std::string type;          ///< ROS message type ("geometry_msgs/PoseStamped").
  std::size_t messages = 0;  ///< Messages on the topic found in the chunks.
};

/// The topics of a bag, in order of their first connection record. Throws core::Error
/// kNotFound, kIo, or kInput (not a 2.0 bag, truncated record, compressed chunk).
std::vector<BagTopic> ListBagTopics(const std::string& path);

/// The poses published on `topic`. Throws core::Error kInput when the topic is absent (listing
/// the topics there are), of an unsupported type, or a message is malformed.
TrajectoryTable ReadBagTrajectory(const std::string& path, const std::string& topic,
                                  const core::LoggerPtr& logger = core::NullLogger());

}  // namespace fieldslam::io
