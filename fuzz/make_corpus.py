#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz targets into fuzz/corpus/<target>/ (docs/FUZZING.md).

Seeds come from the shared real data (small files whole; big ones cut to their first few KB,
on a line boundary for text, with the header's point count rewritten for point clouds), the
io test fixtures, and a few inputs built here for formats the shared data has no small sample
of (ESRI grids, GNSS csv, small valid ROS bags, configs). Targets whose name is in SELECTOR
take a first byte picking the reader variant; their seeds carry it.
Usage: fuzz/make_corpus.py [DATA_DIR]   (default /work/shared/data)
"""
import os
import re
import shutil
import struct
import sys
import zlib

ROOT = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(ROOT)
DATA = sys.argv[1] if len(sys.argv) > 1 else "/work/shared/data"
CORPUS = os.path.join(ROOT, "corpus")
LIMIT = 4096  # bytes a seed keeps of a big file


def read(rel, limit=LIMIT, lines=True):
    path = rel if os.path.isabs(rel) else os.path.join(DATA, rel)
    if not os.path.exists(path):
        return None
    with open(path, "rb") as f:
        b = f.read(limit + 1)
    if len(b) > limit:
        b = b[:limit]
        if lines and b"\n" in b:
            b = b[: b.rfind(b"\n") + 1]
    return b


seeds = {}


def add(target, name, data, selector=None):
    if data is None:
        return
    if selector is not None:
        data = bytes([selector]) + data
    seeds.setdefault(target, {})[name] = data


def cloud_header(data, count_re, new_count):
    """Cuts a point cloud with a binary body to `new_count` points: header rewritten, body cut."""
    head_end = data.find(b"DATA binary\n")
    if head_end >= 0:
        head_end += len(b"DATA binary\n")
    else:
        head_end = data.find(b"end_header\n") + len(b"end_header\n")
    head = data[:head_end]
    for pat in count_re:
        head = re.sub(pat, lambda m: m.group(1) + str(new_count).encode(), head)
    return head, head_end


# KITTI .bin: the first 256 points of real scans, and a truncated point.
for rel in ["kitti_scans", "kitti_raw_excerpt"]:
    d = os.path.join(DATA, rel)
    if os.path.isdir(d):
        for root, _, files in os.walk(d):
            bins = sorted(f for f in files if f.endswith(".bin"))[:1]
            for f in bins:
                b = read(os.path.join(root, f), LIMIT, lines=False)
                add("kitti_bin", rel + "_" + f, b)
                add("kitti_bin", rel + "_cut_" + f, b[:37])
            if bins:
                break

# KITTI calib.txt and times.txt.
add("kitti_calib", "kitti06_calib.txt", read("kitti06_stereo/sequences/06/calib.txt"))
add("kitti_calib", "velo_only.txt", b"Tr: 1 0 0 0 0 1 0 0 0 0 1 0\n")
add("kitti_times", "kitti00_times.txt", read("evo_test/KITTI_00_gt_times.txt", 2048))
add("kitti_times", "backward.txt", b"0.0\n0.1\n0.1\n0.05\n1e300\n-0\n")

# ASL / EuRoC csv: selector 0 imu, 1 gnss, 2 lidar, 3 labels, 4 colour.
imu = read("euroc_v101_excerpt/mav0/imu0/data.csv", 3072)
add("euroc_csv", "imu0_v101.csv", imu, 0)
add("euroc_csv", "imu0_v102.csv", read("euroc_v102_imu_gt/mav0/imu0/data.csv", 2048), 0)
cam = read("euroc_v101_excerpt/mav0/cam0/data.csv", 1024)
add("euroc_csv", "lidar0.csv", cam.replace(b".png", b".pcd") if cam else None, 2)
add("euroc_csv", "label0.csv", cam, 3)
add("euroc_csv", "color0.csv", cam, 0x84)
gnss = (b"#timestamp [ns],latitude [deg],longitude [deg],altitude [m],"
        b"horizontal_accuracy [m],vertical_accuracy [m],num_satellites\n"
        b"1000000000,38.5,-121.75,12.0,0.5,1.0,9\n"
        b"1100000000,38.50001,-121.75002,12.1,0.5,1.0\n"
        b"1200000000,nan,-121.75,12.0,0.5,1.0,9\n")
add("euroc_csv", "gnss0.csv", gnss, 1)

# sensor.yaml: selector 0 imu, 1 camera, 2 stereo, 3 lidar/gnss extrinsics, 4 label/colour.
add("euroc_sensor_yaml", "imu0.yaml", read("euroc_v101_excerpt/mav0/imu0/sensor.yaml"), 0)
add("euroc_sensor_yaml", "cam0.yaml", read("euroc_v101_excerpt/mav0/cam0/sensor.yaml"), 1)
add("euroc_sensor_yaml", "cam1.yaml", read("euroc_v101_excerpt/mav0/cam1/sensor.yaml"), 2)
add("euroc_sensor_yaml", "gt0.yaml", read("euroc_v102_imu_gt/mav0/gt0/sensor.yaml"), 3)
add("euroc_sensor_yaml", "body.yaml", read("euroc_v101_excerpt/mav0/body.yaml"), 4)

# Trajectories: selector 0 TUM, 1 KITTI, 2 KITTI + times, 3 EuRoC, 4 sniffed.
tum = read("euroc_v101_excerpt/groundtruth_tum.txt", 2048)
add("trajectory_tum", "v101_gt.tum", tum)
add("trajectory_tum", "orb_kf_mono.txt", read("evo_test/freiburg1_xyz-ORB_kf_mono.txt"))
add("trajectory_tum", "georeferenced.tum", read("evo_test/georeferenced.tum", 2048))
kitti = read("kitti06_stereo/poses/06.txt", 2048)
euroc = read("evo_test/V102_groundtruth.csv", 2048)
add("trajectory_file", "tum.txt", tum, 0)
add("trajectory_file", "kitti06.txt", kitti, 1)
add("trajectory_file", "kitti13.txt", read("kitti_gt/example_results/example_0/09.txt", 2048), 1)
times = read("evo_test/KITTI_00_gt_times.txt", 512)
if kitti and times:
    n = min(kitti.count(b"\n"), times.count(b"\n"))
    k = b"".join(kitti.splitlines(True)[:n])
    t = b"".join(times.splitlines(True)[:n])
    add("trajectory_file", "kitti_times.txt", k + b"---\n" + t, 2)
add("trajectory_file", "v102_gt.csv", euroc, 3)
add("trajectory_file", "sniff_tum.txt", tum, 4)
add("trajectory_file", "sniff_kitti.txt", kitti, 4)
add("trajectory_file", "sniff_euroc.csv", euroc, 4)

# PCD: the PCL fixture, and an Ouster frame cut to 40 points; selector = time unit.
add("pcd", "pcl_binary_compressed.pcd",
    read(os.path.join(REPO, "test/io/fixtures/pcl_binary_compressed.pcd"), 65536, False), 0)
ouster = read("ouster_moving/frame_000000.pcd", 65536, lines=False)
if ouster:
    head, end = cloud_header(ouster, [rb"(WIDTH )\d+", rb"(POINTS )\d+"], 40)
    add("pcd", "ouster_40.pcd", head + ouster[end:end + 40 * 26], 0)
    add("pcd", "ouster_40_us.pcd", head + ouster[end:end + 40 * 26], 2)
add("pcd", "ascii.pcd", b"VERSION 0.7\nFIELDS x y z intensity t\nSIZE 4 4 4 4 4\n"
    b"TYPE F F F F U\nCOUNT 1 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
    b"POINTS 3\nDATA ascii\n1 2 3 4 0\n5 6 7 8 1000\nnan 0 0 1 2000\n", 0)

# PLY: real files cut to 40 vertices, and an ascii file with a face element.
for rel, name in [("registration_pairs/scan_pair/source.ply", "scan_pair_40.ply"),
                  ("terrain/csf_sample.ply", "csf_40.ply")]:
    b = read(rel, 65536, lines=False)
    if b:
        head, end = cloud_header(b, [rb"(element vertex )\d+"], 40)
        stride = 16 if b"scalar_intensity" in head else 24
        add("ply", name, head + b[end:end + 40 * stride], 0)
add("ply", "ascii_face.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
    b"property float y\nproperty float z\nproperty uchar ring\nproperty double time\n"
    b"element face 1\nproperty list uchar int vertex_indices\nend_header\n"
    b"0 0 0 1 0.1\n1 0 0 2 0.2\n0 1 0 3 0.3\n3 0 1 2\n", 1)
add("ply", "big_endian.ply", b"ply\nformat binary_big_endian 1.0\nelement vertex 2\n"
    b"property float x\nproperty float y\nproperty float z\nproperty uint t\nend_header\n"
    + struct.pack(">fffI", 1, 2, 3, 5) + struct.pack(">fffI", 4, 5, 6, 7), 3)


# ROS bags: the format of test/io/rosbag_io_test.cpp's MakeBag, and evo's bag cut.
def u32(v):
    return struct.pack("<I", v)


def field(name, value):
    return u32(len(name) + 1 + len(value)) + name + b"=" + value


def record(header, data):
    return u32(len(header)) + header + u32(len(data)) + data


def header_msg(sec, nsec):
    return u32(0) + u32(sec) + u32(nsec) + u32(3) + b"map"


def pose(x, qw):
    return struct.pack("<7d", x, 0, 0, 0, 0, 0, qw)


def bag(msgs, compression=b"none"):
    chunk = b""
    for conn, (topic, typ) in enumerate([(b"pose", b"geometry_msgs/PoseStamped"),
                                         (b"odom", b"nav_msgs/Odometry"),
                                         (b"tf", b"geometry_msgs/TransformStamped")]):
        chunk += record(field(b"op", b"\x07") + field(b"conn", u32(conn)) + field(b"topic", topic),
                        field(b"topic", topic) + field(b"type", typ))
    for t, (conn, body) in enumerate(msgs):
        chunk += record(field(b"op", b"\x02") + field(b"conn", u32(conn)) +
                        field(b"time", u32(100 + t) + u32(0)), body)
    return (b"#ROSBAG V2.0\n" +
            record(field(b"op", b"\x03") + field(b"conn_count", u32(3)) +
                   field(b"chunk_count", u32(1)) + field(b"index_pos", bytes(8)), b" " * 16) +
            record(field(b"op", b"\x05") + field(b"compression", compression) +
                   field(b"size", u32(len(chunk))), chunk))


msgs = [(0, header_msg(1, 5) + pose(1.0, 1.0)), (0, header_msg(2, 0) + pose(2.0, 0.7)),
        (1, header_msg(3, 0) + u32(4) + b"base" + pose(3.0, 1.0) + bytes(36 * 8)),
        (2, header_msg(4, 0) + u32(4) + b"base" + struct.pack("<7d", 1, 2, 3, 0, 0, 0, 1))]
add("rosbag", "three_types.bag", bag(msgs))
add("rosbag", "bz2.bag", bag(msgs[:1], b"bz2"))
add("rosbag", "evo_example_cut.bag", read("evo_test/ROS_example.bag", LIMIT, lines=False))

# ESRI ASCII grids.
add("esri_grid", "corner.asc", b"ncols 3\nnrows 2\nxllcorner 100.5\nyllcorner 200\ncellsize 0.5\n"
    b"NODATA_value -9999\n1 2 3\n4 -9999 6\n")
add("esri_grid", "center.asc", b"NCOLS 2\nNROWS 2\nXLLCENTER 0\nYLLCENTER 0\nCELLSIZE 1\n"
    b"1.5e1 2\r\n3 4\r\n")

# CSV tables.
add("csv_table", "carCloudList.csv", read("registration_pairs/libpointmatcher/carCloudList.csv"))
add("csv_table", "cloudList.csv", read("registration_pairs/libpointmatcher/cloudList.csv"))
add("csv_table", "widths.csv", b"# canal survey\nstation_m, width_m, height_m\n0, 2.5, 0.8\n"
    b"10, 2.6, nan\n\n20, 2.4 , 0.7\r\n")

# Position logs.
add("position_log", "kitti00_gps.txt", read("kitti00_gps/KittiGps_converted.txt", 2048))
add("position_log", "sigma_semicolon.csv", b"# total station\ntime;x;y;z;sigma\n0;1;2;3;0.01\n"
    b"1;1.5;2;3;0.02\n1;9;9;9;0.1\n")
add("position_log", "tabs.tsv", b"t\tx\ty\tz\taccuracy\n0.5\t0\t0\t0\t1\n")

# Configs: the dataset sections of the repo's configs, and the representative section.
for f in sorted(os.listdir(os.path.join(REPO, "configs")))[:6]:
    text = open(os.path.join(REPO, "configs", f), "rb").read()
    m = re.search(rb"^dataset:\n(?:[ #].*\n|\n)*", text, re.M)
    if m:
        add("config_yaml", "dataset_" + f, m.group(0))
add("config_yaml", "every_field.yaml",
    b"fuzz:\n  flag: true\n  count: 7\n  stamp_ns: 1403636579763555584\n  rate_hz: 2.5e1\n"
    b"  label: \"quoted \\\" text\"\n  offsets: [1, -2.5, 1e300]\n  names: [a, 'b c']\n"
    b"  items:\n    - {name: first, weight: 2, xyz: [1, 2, 3]}\n    - name: second\n"
    b"  old_inner: {level: -2, mode: slow}\nold_name:\n  mode: off\n"
    b"dataset:\n  format: euroc\n  euroc: {stereo_sync_tolerance_ns: 1000}\n")
add("config_yaml", "typo.yaml", b"dataset:\n  formt: kitti\n")
add("config_override", "overrides.txt",
    b"dataset.format=euroc\nfuzz.offsets=[1, 2]\nfuzz.items=[{name: x}]\nfuzz.inner.level=3\n"
    b"old_name.mode=slow\ndataset.kitti.scan_rate_hz=0.5\nfuzz.label=a=b\n")
add("config_override", "bad.txt", b"=1\nfuzz..count=2\nnoequals\nfuzz.count.deeper=1\n")

# Text point lists: libpointmatcher's csv cut, CloudCompare-like xyz.
add("xyz_text", "car_cloud400.csv", read("registration_pairs/libpointmatcher/car_cloud400.csv", 2048), 0)
add("xyz_text", "plain.xyz", b"// x y z\n1 2 3\n4,5,6\n7;8;9\n", 0)
add("xyz_text", "header_t.txt", b"x y z intensity t\n1 2 3 4 0.1\n5 6 7 8 0.2\n", 1)

# Classified PLY (io/labeled_cloud_io.cpp's layout).
lab = (b"ply\nformat binary_little_endian 1.0\nelement vertex 3"
       b"\nproperty float x\nproperty float y\nproperty float z\n"
       b"property uchar red\nproperty uchar green\nproperty uchar blue\n"
       b"property uchar class\nend_header\n")
for i in range(3):
    lab += struct.pack("<fff4B", i, 2 * i, -i, 10 * i, 20, 30, i)
add("labeled_ply", "three.ply", lab)


# Map files (io/map_file.hpp): keyframes, georeference, layers and an opaque section.
def section(name, payload):
    return (u32(len(name)) + name + struct.pack("<Q", len(payload)) +
            u32(zlib.crc32(payload) & 0xffffffff) + payload)


kfs = struct.pack("<Q", 2)
for i in range(2):
    kfs += struct.pack("<qq", i, 1000000000 * i) + struct.pack("<7d", i, 0, 0, 0, 0, 0, 1)
    kfs += struct.pack("<36d", *[0.01 if r == c else 0 for r in range(6) for c in range(6)])
geo = struct.pack("<10d", 38.5, -121.7, 12, 1, 2, 3, 0, 0, 0, 1)
layers = u32(1) + u32(5) + b"water" + u32(10) + b"water.json" + struct.pack("<Q", 2) + b"{}"
secs = [(b"keyframes", kfs), (b"georeference", geo), (b"mapper_layers", layers),
        (b"lidar_keyframe_scans", b"opaque")]
fsmap = b"FSLMAP\0\0" + u32(1) + u32(len(secs)) + b"".join(section(n, p) for n, p in secs)
add("map_file", "four_sections.fsmap", fsmap, 1)
add("map_file", "four_sections_crc.fsmap", fsmap, 0)

if os.path.isdir(CORPUS):
    shutil.rmtree(CORPUS)
total = 0
for target, files in sorted(seeds.items()):
    d = os.path.join(CORPUS, target)
    os.makedirs(d)
    for name, data in sorted(files.items()):
        with open(os.path.join(d, name), "wb") as f:
            f.write(data)
        total += len(data)
    print(f"{target}: {len(files)} seeds")
print(f"total {total} bytes")
