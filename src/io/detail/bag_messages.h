#pragma once
// Internal to io: the serialized messages of a ROS bag file, read by
// librosbag, or salvaged from a file rosbag cannot open because it was cut
// short. No ROS types here: messages are bytes, decoded by the caller.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace breathcam::detail {

/// One topic of the bag and the type of its messages.
struct BagTopic {
  std::string name;
  std::string datatype;  ///< e.g. "sensor_msgs/Image"
  std::string md5sum;    ///< of the message definition, as the file gives it
};

/// A handle to one message of a topic.
struct BagMessage {
  int64_t record_ns = 0;  ///< the bag's record time, ns
  size_t id = 0;          ///< for BagMessages::read
};

/// Where a salvaged file ends.
struct BagSalvage {
  std::string rosbag_error;  ///< what rosbag said when it could not open the file
  uint64_t file_bytes = 0;   ///< size of the file
  uint64_t read_bytes = 0;   ///< end of the last complete chunk
  int chunks = 0;            ///< complete chunks read
  std::string stop;          ///< why the walk stopped there
};

class BagMessages {
 public:
  /// Opens a bag with rosbag. When rosbag cannot open a file that starts as
  /// a ROS bag 2.0 (no index at its end: cut short, or never closed), the
  /// messages of its complete chunks are salvaged instead (salvage() says
  /// so). Throws Error naming the file when it is missing or not a bag.
  explicit BagMessages(const std::string& path);
  ~BagMessages();
  BagMessages(const BagMessages&) = delete;
  BagMessages& operator=(const BagMessages&) = delete;

  const std::vector<BagTopic>& topics() const;
  /// The topic's messages in record-time order (file order on ties).
  std::vector<BagMessage> messages(const std::string& topic);
  /// The serialized message; the bytes stay valid until the next read.
  const std::vector<uint8_t>& read(const BagMessage& message);
  /// Set when the file was salvaged rather than opened by rosbag.
  const std::optional<BagSalvage>& salvage() const;

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace breathcam::detail
