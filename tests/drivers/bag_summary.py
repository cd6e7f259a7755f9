"""Summarise a ROS1 bag with Debian's python3-rosbag, as an independent reader of what
thermomap's BagWriter wrote. Prints one JSON object: per topic the message type, count, first
and last header stamps (ns; bag times for messages without a header), and details of the first
message (PointCloud2 fields, image size and encoding, CameraInfo model, String data). The C++ test compares it with the simulator's settings."""
import json
import sys

import rosbag


def main(path):
    topics = {}
    with rosbag.Bag(path) as bag:
        info = bag.get_type_and_topic_info().topics
        for topic, meta in info.items():
            topics[topic] = {"type": meta.msg_type, "count": meta.message_count, "stamps": []}
        for topic, msg, t in bag.read_messages():
            entry = topics[topic]
            entry["stamps"].append(msg.header.stamp.to_nsec() if hasattr(msg, "header") else t.to_nsec())
            if "first" in entry:
                continue
            if entry["type"] == "sensor_msgs/PointCloud2":
                entry["first"] = {
                    "fields": [[f.name, f.offset, f.datatype, f.count] for f in msg.fields],
                    "point_step": msg.point_step, "width": msg.width, "height": msg.height,
                    "bytes": len(msg.data), "frame_id": msg.header.frame_id}
            elif entry["type"] == "sensor_msgs/Image":
                entry["first"] = {"width": msg.width, "height": msg.height, "encoding": msg.encoding,
                                  "step": msg.step, "bytes": len(msg.data)}
            elif entry["type"] == "sensor_msgs/CameraInfo":
                entry["first"] = {"width": msg.width, "height": msg.height, "model": msg.distortion_model,
                                  "K": list(msg.K), "D": list(msg.D)}
            elif entry["type"] == "std_msgs/String":
                entry["first"] = {"data": msg.data}
            elif entry["type"] == "sensor_msgs/Imu":
                entry["first"] = {"gyro": [msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z],
                                  "accel": [msg.linear_acceleration.x, msg.linear_acceleration.y,
                                            msg.linear_acceleration.z]}
    for entry in topics.values():
        stamps = entry.pop("stamps")
        entry["first_stamp"] = stamps[0]
        entry["last_stamp"] = stamps[-1]
        entry["monotonic"] = all(b > a for a, b in zip(stamps, stamps[1:]))
    json.dump(topics, sys.stdout)


if __name__ == "__main__":
    main(sys.argv[1])
