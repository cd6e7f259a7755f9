"""Read a bag written by `thermomap record --rig` with Debian's python3-rosbag (independent of
thermomap's reader) and print one JSON object per topic: for PointCloud2 the field layout and,
per scan, the point count, distinct per-point times (one per column), largest ring and time
offset; for Imu the mean |accel| and |gyro|; for every topic the header stamps' count, span and
whether they increase."""
import json
import math
import sys

import numpy
import rosbag


def main(path):
    out = {}
    with rosbag.Bag(path) as bag:
        for topic, meta in bag.get_type_and_topic_info().topics.items():
            out[topic] = {"type": meta.msg_type, "count": meta.message_count, "stamps": []}
        for topic, msg, _ in bag.read_messages():
            e = out[topic]
            e["stamps"].append(msg.header.stamp.to_nsec())
            if e["type"] == "sensor_msgs/PointCloud2":
                fields = {f.name: (f.offset, f.datatype) for f in msg.fields}
                e["fields"] = [[f.name, f.offset, f.datatype] for f in msg.fields]
                e["frame_id"] = msg.header.frame_id
                n = msg.width * msg.height
                layout = numpy.dtype({"names": ["t", "ring"], "formats": ["<u4", "<u2"],
                                      "offsets": [fields["t"][0], fields["ring"][0]], "itemsize": msg.point_step})
                points = numpy.frombuffer(msg.data, dtype=layout, count=n)
                e.setdefault("scans", []).append({
                    "points": n, "columns": int(numpy.unique(points["t"]).size),
                    "max_ring": int(points["ring"].max()) if n else 0, "max_t": int(points["t"].max()) if n else 0})
            elif e["type"] == "sensor_msgs/Imu":
                a, g = msg.linear_acceleration, msg.angular_velocity
                e.setdefault("accel", []).append(math.sqrt(a.x * a.x + a.y * a.y + a.z * a.z))
                e.setdefault("gyro", []).append(math.sqrt(g.x * g.x + g.y * g.y + g.z * g.z))
                e["frame_id"] = msg.header.frame_id
    for e in out.values():
        s = e.pop("stamps")
        e["first_stamp"], e["last_stamp"] = s[0], s[-1]
        e["increasing"] = all(b > a for a, b in zip(s, s[1:]))
        for key in ("accel", "gyro"):
            if key in e:
                values = e.pop(key)
                e["mean_" + key] = sum(values) / len(values)
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main(sys.argv[1])
