"""Dump a ROS1 bag with Debian's python3-rosbag, independently of thermomap's reader: one JSON
line per message with its topic, header stamp and order-dependent float64 sums of the decoded
values (computed in message order, so a C++ reader that sums the same values in the same order
gets bit-identical numbers)."""
import json
import struct
import sys
import zlib

import rosbag

SIZES = {1: "b", 2: "B", 3: "h", 4: "H", 5: "i", 6: "I", 7: "f", 8: "d"}


def cloud(msg):
    fields = {f.name: f for f in msg.fields}
    end = ">" if msg.is_bigendian else "<"
    sums = {"x": 0.0, "y": 0.0, "z": 0.0, "intensity": 0.0, "t": 0.0, "ring": 0.0}
    n = 0
    for row in range(msg.height):
        for col in range(msg.width):
            base = row * msg.row_step + col * msg.point_step
            values = {}
            for name in sums:
                if name in fields:
                    f = fields[name]
                    values[name] = struct.unpack_from(end + SIZES[f.datatype], msg.data, base + f.offset)[0]
            if values["x"] == 0 and values["y"] == 0 and values["z"] == 0:
                continue
            n += 1
            for name, v in values.items():
                sums[name] += float(v)
    return {"points": n, "sums": sums}


def main(path):
    with rosbag.Bag(path) as bag:
        for topic, msg, t in bag.read_messages():
            if not hasattr(msg, "header"):
                continue  # std_msgs/String beside the images (a camera's status): not sensor data
            entry = {"topic": topic, "type": msg._type, "stamp": msg.header.stamp.to_nsec()}
            if msg._type == "sensor_msgs/PointCloud2":
                entry.update(cloud(msg))
            elif msg._type == "sensor_msgs/Imu":
                a, g = msg.linear_acceleration, msg.angular_velocity
                entry["values"] = [g.x, g.y, g.z, a.x, a.y, a.z]
            elif msg._type == "sensor_msgs/Image":
                data = bytes(msg.data)
                entry.update({"width": msg.width, "height": msg.height, "encoding": msg.encoding,
                              "crc32": zlib.crc32(data)})
            elif msg._type == "sensor_msgs/CameraInfo":
                entry.update({"K": list(msg.K), "D": list(msg.D)})
            print(json.dumps(entry))


if __name__ == "__main__":
    main(sys.argv[1])
