"""plot_recall_qps.py: the SVG it draws from an index_bench run, and its
refusals."""

import json
import os
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_recall_qps  # noqa: E402

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)),
                      "plot_recall_qps.py")
SVG = "{http://www.w3.org/2000/svg}"


def run_json(indexes=2):
    """An index_bench --faiss --json object, as the bench prints it."""
    faiss = [{"m": 16 * (i + 1), "ef_construction": 100, "build_s": 1.0,
              "bytes_per_descriptor": 2300.0,
              "rows": [{"ef_search": ef, "recall_at_k": r, "p50_ms": 1.0,
                        "p99_ms": 2.0, "qps": q}
                       for ef, r, q in [(16, 0.90, 8000.0),
                                        (64, 0.96, 3000.0 - 500 * i),
                                        (256, 0.995, 900.0)]]}
             for i in range(indexes)]
    return {"n": 100000, "dim": 540, "profile": "paper", "k": 10,
            "threads": 2,
            "radish_curve": [{"setting": "default, cf=8", "recall_at_k": 0.98,
                              "p50_ms": 0.3, "p99_ms": 0.5, "qps": 6000.0},
                             {"setting": "checks=64 cf=2",
                              "recall_at_k": 0.93, "p50_ms": 0.1,
                              "p99_ms": 0.2, "qps": 20000.0}],
            "faiss": {"ivf_l1": "unsupported", "indexes": faiss},
            "versus_faiss": [{"recall_at_least": 0.95},
                             {"recall_at_least": 0.99}]}


class PlotTest(unittest.TestCase):
    def test_one_curve_per_index_and_radish(self):
        text = "describing...\n" + json.dumps(run_json(indexes=3)) + "\n"
        root = ET.fromstring(plot_recall_qps.render_svg(
            plot_recall_qps.load_run(text)))
        curves = root.findall(f"{SVG}polyline")
        self.assertEqual(len(curves), 4)
        titles = [c.find(f"{SVG}title").text for c in curves]
        self.assertEqual(titles[0], "radish (plain search)")
        self.assertIn("FAISS HNSW M=48 efC=100", titles)
        # One marker per measured point: 2 radish + 3 x 3 FAISS.
        self.assertEqual(len(root.findall(f"{SVG}circle")), 11)

    def test_more_qps_is_higher_and_more_recall_is_right(self):
        root = ET.fromstring(plot_recall_qps.render_svg(run_json()))
        radish = root.findall(f"{SVG}polyline")[0]
        points = [tuple(map(float, p.split(",")))
                  for p in radish.get("points").split()]
        # Sorted by recall: 0.93 at 20000 qps, then 0.98 at 6000 qps.
        (x1, y1), (x2, y2) = points
        self.assertLess(x1, x2)
        self.assertLess(y1, y2)  # SVG y grows downwards

    def test_refuses_a_run_without_faiss(self):
        run = run_json()
        run["faiss"]["indexes"] = []
        with self.assertRaisesRegex(plot_recall_qps.PlotError, "--faiss"):
            plot_recall_qps.load_run(json.dumps(run))

    def test_refuses_output_without_json(self):
        with self.assertRaisesRegex(plot_recall_qps.PlotError, "--json"):
            plot_recall_qps.load_run("method recall p50\nexact 1.0 2.0\n")

    def test_command_line_writes_the_file_or_says_why_not(self):
        with tempfile.TemporaryDirectory() as d:
            good = os.path.join(d, "run.txt")
            with open(good, "w") as f:
                f.write(json.dumps(run_json()) + "\n")
            svg = os.path.join(d, "out.svg")
            done = subprocess.run([sys.executable, SCRIPT, good, svg],
                                  capture_output=True, text=True)
            self.assertEqual(done.returncode, 0, done.stderr)
            ET.parse(svg)
            missing = subprocess.run(
                [sys.executable, SCRIPT, os.path.join(d, "none.txt"),
                 os.path.join(d, "never.svg")],
                capture_output=True, text=True)
            self.assertEqual(missing.returncode, 1)
            self.assertIn("plot_recall_qps:", missing.stderr)
            self.assertFalse(os.path.exists(os.path.join(d, "never.svg")))


if __name__ == "__main__":
    unittest.main()
