"""Converts a human recording (Kinect v2 CSV, BVH, OpenPose 3D, ...) to the plain riskspace CSV (twin of
03_convert_recording.cpp), printing what the reader found; the output is read back to check it.
    03_convert_recording.py FILE [--rate HZ] [--scale M_PER_UNIT] [-o OUT.csv]"""
import argparse
import sys

import riskspace as rs

parser = argparse.ArgumentParser()
parser.add_argument("file")
parser.add_argument("--rate", type=float, default=0.0, help="frame rate (OpenPose has no timestamps)")
parser.add_argument("--scale", type=float, default=0.0, help="metres per file unit (BVH)")
parser.add_argument("-o", dest="out")
args = parser.parse_args()
try:
    rec = rs.read_recording(args.file, rs.RecordingOptions(frame_rate_hz=args.rate, length_scale=args.scale))
except rs.Error as e:
    print(f"error: {e}", file=sys.stderr)
    raise SystemExit(2)
r = rec.report
print(f"{rec.format}: {r.frames} frames, {rec.duration:.3f} s, nominal {rec.nominal_rate_hz:.3f} Hz", file=sys.stderr)
print(f"  untracked {r.untracked_joints}, inferred {r.inferred_joints}, NaN {r.nan_joints} joint samples; "
      f"{r.out_of_order_frames} out of order, {r.gaps} gaps", file=sys.stderr)
print("  joints: " + " ".join(n for n, has in zip(rs.HUMAN_JOINTS, rec.has) if has), file=sys.stderr)
for note in r.notes:
    print(f"  note: {note}", file=sys.stderr)
csv = rs.write_riskspace_csv(rec)
back = rs.read_recording_text(csv, "converted")  # the plain format reads back
if back.num_frames != rec.num_frames:
    raise SystemExit(1)
if args.out:
    with open(args.out, "w") as f:
        f.write(csv)
    print(f"wrote {args.out}", file=sys.stderr)
else:
    sys.stdout.write(csv)
