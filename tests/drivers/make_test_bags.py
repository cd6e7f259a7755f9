"""Write the test bags for thermomap's BagReader with Debian's python3-rosbag, independently of
thermomap's writer, and the values a correct reader must decode from them (expected.json).

  make_test_bags.py OUT_DIR [JPEG]

conventions.bag (and its bz2 and lz4 compressed twins): one topic per per-point time convention (Ouster t, Livox ROS driver 2
timestamp ns, Hesai timestamp s, Velodyne time s relative, no time field, a big-endian cloud,
livox_ros_driver/CustomMsg written from its definition byte by byte), images of every encoding,
16-bit and 8-bit PNG, a JPEG, CameraInfo. bad.bag: one topic per kind of bad input."""
import json
import math
import os
import struct
import sys
import zlib

import rosbag
import rospy
from sensor_msgs.msg import CameraInfo, CompressedImage, Image, Imu, PointCloud2, PointField
from std_msgs.msg import Header, String

S0 = 1_700_000_000 * 10**9
N = 64  # points per scan: 4 rings x 16 azimuths, one turn clockwise in 0.1 s
PERIOD_NS = 100_000_000


def stamp(ns):
    return rospy.Time(ns // 10**9, ns % 10**9)


def header(ns, frame="lidar"):
    return Header(stamp=stamp(ns), frame_id=frame)


def llround(x):
    return int(math.copysign(math.floor(abs(x) + 0.5), x))


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def spin_point(j):
    """Point j of a scan: azimuth turning clockwise, ring j % 4, true time j * 0.1 s / N."""
    ring = j % 4
    a = -2 * math.pi * j / N
    r = 5.0 + ring
    return (r * math.cos(a), r * math.sin(a), 0.1 * ring - 0.2), ring, j * PERIOD_NS // N


def no_return(j):
    return j % 13 == 5


def cloud_msg(ns, fields, point_step, pack, height=1, big_endian=False):
    """fields: [(name, offset, datatype)]; pack(j) -> bytes of point j (point_step long)."""
    m = PointCloud2()
    m.header = header(ns)
    m.height = height
    m.width = N // height
    m.fields = [PointField(name=n, offset=o, datatype=d, count=1) for n, o, d in fields]
    m.is_bigendian = big_endian
    m.point_step = point_step
    m.row_step = point_step * m.width
    data = bytearray()
    for row in range(height):
        for col in range(m.width):
            j = col * height + row if height > 1 else col
            b = pack(j)
            assert len(b) == point_step
            data += b
    m.data = bytes(data)
    m.is_dense = False
    return m


F32, F64, U8, U16, U32 = PointField.FLOAT32, PointField.FLOAT64, PointField.UINT8, PointField.UINT16, PointField.UINT32


def xyz_of(j):
    p, _, _ = spin_point(j)
    return (0.0, 0.0, 0.0) if no_return(j) else p


def expected_cloud(stamp_ns, offsets, points, rings, intensities, double_xyz=False, order=None):
    """The decoded cloud: points in storage order, no-return points left out."""
    kept = [j for j in (order or range(N)) if not no_return(j)]
    return {"stamp": stamp_ns, "offsets": [offsets[j] for j in kept],
            "points": [[(v if double_xyz else f32(v)) for v in points[j]] for j in kept],
            "rings": [rings[j] for j in kept] if rings is not None else [],
            "intensity": [intensities[j] for j in kept]}


def write_conventions(bag, expected):
    for k in range(3):
        s = S0 + k * PERIOD_NS
        pts = [xyz_of(j) for j in range(N)]
        rings = [spin_point(j)[1] for j in range(N)]
        true_t = [spin_point(j)[2] for j in range(N)]
        inten = [float(j % 7) for j in range(N)]

        # Ouster ROS: organised (rings x columns), t uint32 ns from the header stamp, padding.
        def ouster(j):
            x, y, z = pts[j]
            return struct.pack("<fff4xfIHHHxxIxxxxxxxx", x, y, z, inten[j], true_t[j], 100 + j, rings[j], 7, 5000)
        bag.write("/ouster/points", cloud_msg(s, [("x", 0, F32), ("y", 4, F32), ("z", 8, F32), ("intensity", 16, F32),
                                                 ("t", 20, U32), ("reflectivity", 24, U16), ("ring", 26, U16),
                                                 ("ambient", 28, U16), ("range", 32, U32)], 44, ouster, height=4),
                  stamp(s))
        expected.setdefault("/ouster/points", []).append(expected_cloud(s, true_t, pts, rings, inten, order=[c * 4 + r for r in range(4) for c in range(N // 4)]))

        # Livox ROS driver 2: timestamp float64, absolute ns; header stamp = first point.
        livox_ts = [float(s + true_t[j]) for j in range(N)]
        def livox(j):
            x, y, z = pts[j]
            return struct.pack("<ffffBBd", x, y, z, inten[j], 0x10, rings[j], livox_ts[j])
        bag.write("/livox/lidar", cloud_msg(s, [("x", 0, F32), ("y", 4, F32), ("z", 8, F32), ("intensity", 12, F32),
                                               ("tag", 16, U8), ("line", 17, U8), ("timestamp", 18, F64)], 26, livox),
                  stamp(s))
        kept = [j for j in range(N) if not no_return(j)]
        first = min(int(livox_ts[j]) for j in kept)
        expected.setdefault("/livox/lidar", []).append(
            expected_cloud(first, [int(livox_ts[j]) - first for j in range(N)], pts, rings, inten))

        # Hesai: timestamp float64 in absolute seconds.
        hesai_ts = [(s + true_t[j]) / 1e9 for j in range(N)]
        def hesai(j):
            x, y, z = pts[j]
            return struct.pack("<ffffdH", x, y, z, inten[j], hesai_ts[j], rings[j])
        bag.write("/hesai/pandar", cloud_msg(s, [("x", 0, F32), ("y", 4, F32), ("z", 8, F32), ("intensity", 12, F32),
                                                ("timestamp", 16, F64), ("ring", 24, U16)], 26, hesai), stamp(s))
        abs_ns = [llround(hesai_ts[j] * 1e9) for j in range(N)]
        first = min(abs_ns[j] for j in kept)
        expected.setdefault("/hesai/pandar", []).append(
            expected_cloud(first, [a - first for a in abs_ns], pts, rings, inten))

        # Velodyne: time float32 s relative to the header stamp, which lies 2 ms into the scan.
        vel_t = [f32((true_t[j] - 2_000_000) / 1e9) for j in range(N)]
        def velodyne(j):
            x, y, z = pts[j]
            return struct.pack("<ffffHf", x, y, z, inten[j], rings[j], vel_t[j])
        hs = s + 2_000_000
        bag.write("/velodyne_points", cloud_msg(hs, [("x", 0, F32), ("y", 4, F32), ("z", 8, F32),
                                                    ("intensity", 12, F32), ("ring", 16, U16), ("time", 18, F32)],
                                                22, velodyne), stamp(hs))
        rel = [llround(vel_t[j] * 1e9) for j in range(N)]
        first = min(rel[j] for j in kept)
        expected.setdefault("/velodyne_points", []).append(
            expected_cloud(hs + first, [r - first for r in rel], pts, rings, inten))

        # No time field: a reader derives it from the azimuth; the truth is true_t.
        def notime(j):
            x, y, z = pts[j]
            return struct.pack("<ffffH", x, y, z, inten[j], rings[j])
        bag.write("/notime/points", cloud_msg(s, [("x", 0, F32), ("y", 4, F32), ("z", 8, F32),
                                                 ("intensity", 12, F32), ("ring", 16, U16)], 18, notime), stamp(s))
        expected.setdefault("/notime/points", []).append(expected_cloud(s, true_t, pts, rings, inten))

        # Big-endian, float64 coordinates, uint8 intensity, t uint32.
        def big(j):
            x, y, z = pts[j]
            return struct.pack(">dddBI", x, y, z, j % 7, true_t[j])
        bag.write("/bigendian/points", cloud_msg(s, [("x", 0, F64), ("y", 8, F64), ("z", 16, F64),
                                                    ("intensity", 24, U8), ("t", 25, U32)], 29, big,
                                                 big_endian=True), stamp(s))
        expected.setdefault("/bigendian/points", []).append(expected_cloud(s, true_t, pts, None, inten, double_xyz=True))

        # livox_ros_driver/CustomMsg, serialized by hand from its definition.
        body = struct.pack("<III", k, s // 10**9, s % 10**9) + struct.pack("<I", 5) + b"livox"
        body += struct.pack("<QIB3s", s, N, 1, b"\0\0\0") + struct.pack("<I", N)
        for j in range(N):
            x, y, z = pts[j]
            body += struct.pack("<IfffBBB", true_t[j], x, y, z, int(inten[j]), 0x10, rings[j])
        bag.write("/livox/custom", ("livox_ros_driver/CustomMsg", body, LIVOX_MD5, LivoxCustomMsg), stamp(s), raw=True)
        expected.setdefault("/livox/custom", []).append(expected_cloud(s, true_t, pts, rings, inten))


LIVOX_MD5 = "e4d6829bdfe657cb6c21a746c86b21a6"


class LivoxCustomMsg:
    _type = "livox_ros_driver/CustomMsg"
    _md5sum = LIVOX_MD5
    _full_text = """Header header
uint64 timebase
uint32 point_num
uint8 lidar_id
uint8[3] rsvd
CustomPoint[] points
================================================================================
MSG: std_msgs/Header
uint32 seq
time stamp
string frame_id
================================================================================
MSG: livox_ros_driver/CustomPoint
uint32 offset_time
float32 x
float32 y
float32 z
uint8 reflectivity
uint8 tag
uint8 line
"""


def png(width, height, bit_depth, rows):
    """A greyscale PNG from rows of ints (pure Python: an encoder independent of OpenCV)."""
    raw = bytearray()
    for row in rows:
        raw.append(0)
        for v in row:
            raw += struct.pack(">H", v) if bit_depth == 16 else bytes([v])
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth, 0, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(bytes(raw))) + chunk(b"IEND", b""))


def image(ns, w, h, encoding, step, data, big_endian=0):
    return Image(header=header(ns, "cam"), height=h, width=w, encoding=encoding, is_bigendian=big_endian, step=step,
                 data=bytes(data))


def write_images(bag, expected, jpeg_path):
    s = S0 + 5_000_000
    w, h = 7, 5
    # Packed values a reader must deliver, row by row without padding.
    rgb = [(x * 30 + y) % 256 for y in range(h) for x in range(w) for c in range(3)]
    padded = bytearray()
    for y in range(h):
        padded += bytes(rgb[y * w * 3:(y + 1) * w * 3]) + b"\xee" * 5
    bag.write("/img/rgb8", image(s, w, h, "rgb8", w * 3 + 5, padded), stamp(s))
    expected["/img/rgb8"] = {"stamp": s, "width": w, "height": h, "format": "rgb8", "bytes": rgb}
    bag.write("/img/bgr8", image(s, w, h, "bgr8", w * 3, rgb), stamp(s))
    expected["/img/bgr8"] = {"stamp": s, "width": w, "height": h, "format": "bgr8", "bytes": rgb}
    mono = [(x * 13 + y * 50) % 256 for y in range(h) for x in range(w)]
    bag.write("/img/mono8", image(s, w, h, "mono8", w, mono), stamp(s))
    expected["/img/mono8"] = {"stamp": s, "width": w, "height": h, "format": "mono8", "bytes": mono}
    counts = [1000 * x + 7 * y + 40000 for y in range(h) for x in range(w)]
    le = b"".join(struct.pack("<H", v) for v in counts)
    be = b"".join(struct.pack(">H", v) for v in counts)
    bag.write("/img/mono16", image(s, w, h, "mono16", 2 * w, le), stamp(s))
    bag.write("/img/mono16_be", image(s, w, h, "mono16", 2 * w, be, big_endian=1), stamp(s))
    for topic in ("/img/mono16", "/img/mono16_be"):
        expected[topic] = {"stamp": s, "width": w, "height": h, "format": "mono16", "bytes": list(le)}
    # Flat colour (R, G, B) = (200, 100, 50) mosaiced in each Bayer pattern.
    colour = {"r": 200, "g": 100, "b": 50}
    for pattern in ("rggb", "bggr", "gbrg", "grbg"):
        bw, bh = 8, 6
        mosaic = [colour[pattern[(y % 2) * 2 + (x % 2)]] for y in range(bh) for x in range(bw)]
        bag.write("/img/bayer_" + pattern, image(s, bw, bh, "bayer_" + pattern + "8", bw, mosaic), stamp(s))
        if pattern == "rggb":
            expected["/img/bayer_rggb"] = {"stamp": s, "width": bw, "height": bh, "format": "bayer_rggb8",
                                           "bytes": mosaic}
        else:
            expected["/img/bayer_" + pattern] = {"stamp": s, "width": bw, "height": bh, "format": "rgb8",
                                                 "interior_rgb": [200, 100, 50]}
    rows16 = [[(1000 * x + 9 * y * y) % 65536 for x in range(w)] for y in range(h)]
    bag.write("/img/png16", CompressedImage(header=header(s, "thermal"), format="mono16; png compressed",
                                            data=png(w, h, 16, rows16)), stamp(s))
    expected["/img/png16"] = {"stamp": s, "width": w, "height": h, "format": "mono16",
                              "bytes": list(b"".join(struct.pack("<H", v) for r in rows16 for v in r))}
    rows8 = [[(x * 31 + y) % 256 for x in range(w)] for y in range(h)]
    bag.write("/img/png8", CompressedImage(header=header(s, "thermal"), format="png", data=png(w, h, 8, rows8)),
              stamp(s))
    expected["/img/png8"] = {"stamp": s, "width": w, "height": h, "format": "mono8",
                             "bytes": [v for r in rows8 for v in r]}
    if jpeg_path:
        with open(jpeg_path, "rb") as f:
            bag.write("/img/jpeg", CompressedImage(header=header(s, "rgb"), format="jpeg", data=f.read()), stamp(s))
        expected["/img/jpeg"] = {"stamp": s, "file": jpeg_path}
    info = CameraInfo(header=header(s, "rgb"), height=512, width=640, distortion_model="plumb_bob",
                      D=[-0.2, 0.05, 0.001, -0.002, 0.01], K=[500.5, 0, 320.25, 0, 501.5, 255.75, 0, 0, 1],
                      R=[1, 0, 0, 0, 1, 0, 0, 0, 1], P=[500.5, 0, 320.25, 0, 0, 501.5, 255.75, 0, 0, 0, 1, 0])
    bag.write("/img/camera_info", info, stamp(s))
    expected["/img/camera_info"] = {"stamp": s, "fx": 500.5, "fy": 501.5, "cx": 320.25, "cy": 255.75,
                                    "D": [-0.2, 0.05, 0.001, -0.002, 0.01], "width": 640, "height": 512}


def imu(ns, ax=0.0):
    m = Imu(header=header(ns, "imu"))
    m.linear_acceleration.x, m.linear_acceleration.z = ax, 9.81
    m.angular_velocity.z = 0.01
    return m


def write_bad(bag, skipped):
    s = S0
    for k, t in enumerate([1, 2, 3, 2.5, 4]):  # one stamp goes backwards
        bag.write("/imu", imu(s + int(t * 1e7), ax=k), stamp(s + k * 10_000_000))
    skipped["/imu: stamp going backwards"] = 1
    good = imu(s)
    buf = __import__("io").BytesIO()
    good.serialize(buf)
    bag.write("/imu_truncated", ("sensor_msgs/Imu", buf.getvalue()[:100], Imu._md5sum, Imu), stamp(s), raw=True)
    skipped["/imu_truncated: truncated sensor_msgs/Imu"] = 1
    bag.write("/img/yuv", image(s, 4, 2, "yuv422", 8, bytes(16)), stamp(s))
    skipped["/img/yuv: Image encoding 'yuv422' is not supported"] = 1
    bag.write("/img/zero", image(s, 0, 0, "mono8", 0, b""), stamp(s))
    skipped["/img/zero: zero-size Image"] = 1
    bag.write("/img/short", image(s, 4, 4, "mono16", 8, bytes(20)), stamp(s))
    skipped["/img/short: Image data shorter than step * height"] = 1
    pack = lambda j: struct.pack("<ff", 1.0, 2.0)
    bag.write("/cloud/noz", cloud_msg(s, [("x", 0, F32), ("y", 4, F32)], 8, pack), stamp(s))
    skipped["/cloud/noz: PointCloud2 without z field"] = 1
    bag.write("/cloud/outside", cloud_msg(s, [("x", 0, F32), ("y", 4, F32), ("z", 6, F32)], 8, pack), stamp(s))
    skipped["/cloud/outside: PointCloud2 field z lies outside point_step"] = 1
    short = cloud_msg(s, [("x", 0, F32), ("y", 4, F32), ("z", 8, F32)], 12, lambda j: struct.pack("<fff", 1, 2, 3))
    short.data = short.data[:-1]
    bag.write("/cloud/short", short, stamp(s))
    skipped["/cloud/short: PointCloud2 data shorter than height * row_step"] = 1
    bag.write("/img/garbage", CompressedImage(header=header(s), format="jpeg", data=b"\xff\xd8\xff not a jpeg"),
              stamp(s))
    skipped["/img/garbage: CompressedImage that OpenCV cannot decode"] = 1
    bag.write("/img/gif", CompressedImage(header=header(s), format="png", data=b"GIF89a\x01\x00\x01\x00"), stamp(s))
    skipped["/img/gif: CompressedImage data is neither PNG nor JPEG"] = 1
    info = CameraInfo(header=header(s), height=4, width=4, distortion_model="equidistant", D=[0, 0, 0, 0],
                      K=[1, 0, 2, 0, 1, 2, 0, 0, 1])
    bag.write("/info/equidistant", info, stamp(s))
    skipped["/info/equidistant: CameraInfo distortion model 'equidistant' is not plumb_bob"] = 1
    bag.write("/chatter", String(data="hello"), stamp(s))


def main(out_dir, jpeg_path=None):
    os.makedirs(out_dir, exist_ok=True)
    expected = {}
    for name, compression in (("conventions.bag", "none"), ("conventions_bz2.bag", "bz2"),
                              ("conventions_lz4.bag", "lz4")):
        expected = {}
        with rosbag.Bag(os.path.join(out_dir, name), "w", compression=compression) as bag:
            write_conventions(bag, expected)
            write_images(bag, expected, jpeg_path)
    skipped = {}
    with rosbag.Bag(os.path.join(out_dir, "bad.bag"), "w") as bag:
        write_bad(bag, skipped)
    with open(os.path.join(out_dir, "expected.json"), "w") as f:
        json.dump({"messages": expected, "skipped": skipped}, f)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else None)
