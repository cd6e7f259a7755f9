"""Write the fuzz targets' seed corpora (fuzz/corpus/<target>/) from the real Ouster captures
in shared/data/ouster and from PointCloud2 layouts of the common drivers.

  make_corpus.py SHARED_DATA_OUSTER_DIR FUZZ_CORPUS_DIR [BAG...]

The ros_messages seeds are the serialized messages of the given bags (the test bags of
tests/drivers/make_test_bags.py and the Ouster packet bag), at most three per topic."""
import math
import os
import struct
import sys


def udp_payloads(path):
    d = open(path, "rb").read()
    off, out = 24, []
    while off + 16 <= len(d):
        _, _, incl, _ = struct.unpack_from("<IIII", d, off)
        off += 16
        pkt = d[off:off + incl]
        off += incl
        ip = pkt[14:]
        l4 = ip[(ip[0] & 15) * 4:]
        out.append((struct.unpack_from(">H", l4, 2)[0], l4[8:]))
    return out


def eagle_crop(packet, beams_in, beams_out, pixel):
    """An eagle-profile packet cut down to its first beams_out beams per column."""
    head, cols = packet[:32], []
    col_in = 12 + pixel * beams_in
    for c in range(16):
        col = packet[32 + c * col_in:32 + (c + 1) * col_in]
        cols.append(col[:12 + pixel * beams_out])
    return head + b"".join(cols) + packet[-32:]


def rng19_from_rng15(packet):
    """The RNG15 packet's first 8 beams re-encoded as RNG19_RFL8_SIG16_NIR16 pixels."""
    out = bytearray(packet[:32])
    for c in range(16):
        col = packet[32 + c * 524:32 + (c + 1) * 524]
        out += col[:12]
        for b in range(8):
            rng, rfl, nir = struct.unpack_from("<HBB", col, 12 + 4 * b)
            out += struct.pack("<IBxHHxx", (rng & 0x7FFF) * 8, rfl, nir * 4, nir)
    return bytes(out + packet[-32:])


def main(ouster, corpus):
    o = os.path.join(corpus, "ouster_packet")
    os.makedirs(o, exist_ok=True)
    os1 = [p for _, p in udp_payloads(os.path.join(ouster, "OS-1-32-G_v2.1.1_1024x10.pcap"))]
    os0 = udp_payloads(os.path.join(ouster, "OS-0-128-U1_v2.3.0_1024x10.pcap"))
    lidar0 = [p for port, p in os0 if len(p) == 8448]
    imu0 = [p for port, p in os0 if len(p) == 48]
    zm = [p for port, p in udp_payloads(os.path.join(ouster, "imu_zm_no_lidar.pcap")) if len(p) == 452]
    seeds = {
        "legacy32_two_packets": b"\0" + os1[0] + os1[1],
        "legacy32_frame_change": b"\0" + os1[-1] + os1[0][:-1],
        "rng19_8beams": b"\1" + rng19_from_rng15(lidar0[0]) + rng19_from_rng15(lidar0[1]),
        "rng15_16beams": b"\2" + eagle_crop(lidar0[0], 128, 16, 4) + eagle_crop(lidar0[-1], 128, 16, 4),
        "imu_legacy": b"\3" + imu0[0] + imu0[1],
        "imu_accel32_gyro32_nmea": b"\4" + zm[0],
    }
    for name, data in seeds.items():
        open(os.path.join(o, name), "wb").write(data)

    p = os.path.join(corpus, "pointcloud2")
    os.makedirs(p, exist_ok=True)
    names = ["x", "y", "z", "intensity", "reflectivity", "ring", "line", "t", "time", "timestamp", "other"]
    layouts = {  # fields (name, offset, datatype), point_step, big endian
        "ouster": ([("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("intensity", 16, 7), ("t", 20, 6), ("ring", 26, 4)], 32, 0),
        "livox2": ([("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("intensity", 12, 7), ("line", 17, 2), ("timestamp", 18, 8)], 26, 0),
        "velodyne": ([("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("intensity", 12, 7), ("ring", 16, 4), ("time", 18, 7)], 22, 0),
        "hesai": ([("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("intensity", 12, 7), ("timestamp", 16, 8), ("ring", 24, 4)], 26, 0),
        "notime": ([("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("intensity", 12, 7)], 16, 0),
        "bigendian": ([("x", 0, 8), ("y", 8, 8), ("z", 16, 8), ("t", 24, 6)], 28, 1),
    }
    stamp = (1_700_000_000, 123_456_789)
    for name, (fields, step, be) in layouts.items():
        width, height = 24, 2
        head = bytes([len(fields)])
        for f, off, dt in fields:
            head += bytes([names.index(f), off, dt, 1])
        head += bytes([be | (height << 1)]) + struct.pack("<BHH", step, step * width, width) + struct.pack("<II", *stamp)
        data = bytearray(step * width * height)
        end = ">" if be else "<"
        for i in range(width * height):
            a = -2 * math.pi * i / (width * height)
            values = {"x": 5 * math.cos(a), "y": 5 * math.sin(a), "z": 0.1 * (i % 4), "intensity": i, "reflectivity": i,
                      "ring": i % 4, "line": i % 4, "t": i * 1000, "time": i * 1e-6,
                      "timestamp": (stamp[0] * 1e9 + stamp[1] + i * 1000) if name == "livox2" else stamp[0] + i * 1e-6}
            for f, off, dt in fields:
                fmt = {2: "B", 4: "H", 6: "I", 7: "f", 8: "d"}[dt]
                v = values[f]
                struct.pack_into(end + fmt, data, i * step + off, int(v) if fmt in "BHI" else v)
        open(os.path.join(p, name), "wb").write(head + bytes(data))


ROS_TYPES = ["sensor_msgs/Imu", "sensor_msgs/PointCloud2", "livox_ros_driver/CustomMsg", "sensor_msgs/Image",
             "sensor_msgs/CompressedImage", "sensor_msgs/CameraInfo", "std_msgs/String", "ouster_ros/PacketMsg"]


def ros_seeds(bags, corpus):
    import rosbag
    out = os.path.join(corpus, "ros_messages")
    os.makedirs(out, exist_ok=True)
    for path in bags:
        per_topic = {}
        with rosbag.Bag(path) as bag:
            for topic, raw, _ in bag.read_messages(raw=True):
                kind, data = raw[0], raw[1]
                if kind not in ROS_TYPES or per_topic.get(topic, 0) >= 3 or len(data) > 20000:
                    continue
                per_topic[topic] = per_topic.get(topic, 0) + 1
                name = "%s_%s_%d" % (os.path.basename(path).split(".")[0], topic.strip("/").replace("/", "_"),
                                     per_topic[topic])
                open(os.path.join(out, name), "wb").write(bytes([ROS_TYPES.index(kind)]) + data)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
    ros_seeds(sys.argv[3:], sys.argv[2])
