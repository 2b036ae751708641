"""The Python client against a real radish-extractor process.

Run by CTest with RADISH_EXTRACTOR_BIN set; uses only Debian's python3-grpcio
and python3-protobuf.
"""
import json
import os
import socket
import subprocess
import tempfile
import threading
import unittest

import grpc  # noqa: E402
import numpy as np  # noqa: E402
import radish_client  # noqa: E402
from radish_client import Descriptor, ItemError, Params  # noqa: E402

CUBE_OBJ = b"""v -1 -1 -1\nv 1 -1 -1\nv -1 1 -1\nv 1 1 -1
v -1 -1 1\nv 1 -1 1\nv -1 1 1\nv 1 1 1
f 1 3 2\nf 2 3 4\nf 5 6 7\nf 6 8 7\nf 1 2 5\nf 2 6 5
f 3 7 4\nf 4 7 8\nf 1 5 3\nf 3 5 7\nf 2 4 6\nf 4 8 6
"""


# A face naming vertices the file does not have: the extractor refuses it.
BROKEN_OBJ = b"v 0 0 0\nf 1 2 3\n"

SHAPES_DEV = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..",
                          "shared", "data", "shapes-dev", "meshes")


def record_sizes(params):
    """(len G, len L) a record of these Params has (docs/descriptor.md): G is
    the (phi, theta) bins or 6 cube faces of cube_cells^2 cells, plus
    harmonic_shells x harmonic_bands energies; L 36 Zernike magnitudes a
    view; both once per frame."""
    if params.cube_cells:
        g = 6 * params.cube_cells ** 2
    else:
        g = round(180 / params.bin_degrees) * round(360 / params.bin_degrees)
    g += (params.harmonic_shells or 0) * (params.harmonic_bands or 0)
    frames = max(1, len(params.frames))
    return g * frames, params.views * 36 * frames


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class ExtractorClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.addr = "127.0.0.1:%d" % free_port()
        cls.log = tempfile.NamedTemporaryFile(prefix="py-extractor-", suffix=".log", delete=False)
        cls.proc = subprocess.Popen(
            [os.environ["RADISH_EXTRACTOR_BIN"], "--listen=" + cls.addr,
             "--workers=1", "--renderer=cpu"], stdout=cls.log, stderr=subprocess.STDOUT)
        channel = grpc.insecure_channel(cls.addr)
        grpc.channel_ready_future(channel).result(timeout=20)
        channel.close()
        cls.tmp = tempfile.TemporaryDirectory(prefix="py-extractor-")
        cls.cube = os.path.join(cls.tmp.name, "cube.obj")
        cls.broken = os.path.join(cls.tmp.name, "broken.obj")
        with open(cls.cube, "wb") as f:
            f.write(CUBE_OBJ)
        with open(cls.broken, "wb") as f:
            f.write(BROKEN_OBJ)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()
        cls.proc.terminate()
        code = cls.proc.wait(timeout=15)
        if code != 0:
            raise AssertionError("radish-extractor exited %d on SIGTERM" % code)

    def setUp(self):
        self.ex = radish_client.Extractor(self.addr)

    def tearDown(self):
        self.ex.close()

    def assert_record_shape(self, d):
        self.assertIsInstance(d, Descriptor)
        self.assertEqual((d.global_part.dtype, d.local.dtype), (np.float32, np.float32))
        self.assertEqual((d.global_part.size, d.local.size), record_sizes(d.params))

    def test_describe_gives_the_spec_record_when_asked(self):
        params, _ = radish_client.profile("paper")
        d = self.ex.describe(data=CUBE_OBJ, filename="cube.obj", params=params)
        self.assertEqual(d.version, "radish-rd/1")
        self.assertEqual(d.params, params)  # the paper profile sets every field
        self.assert_record_shape(d)
        self.assertEqual((d.params_key, d.metric), ("", "mean_l1"))
        self.assertEqual((d.facts.vertices, d.facts.triangles), (8, 12))
        self.assertAlmostEqual(d.facts.total_area, 24.0, places=5)
        self.assertAlmostEqual(d.facts.radius, 3 ** 0.5, places=6)
        np.testing.assert_allclose(d.facts.center, (0, 0, 0), atol=1e-6)

    def test_the_default_is_the_radish_profile(self):
        d = self.ex.describe(data=CUBE_OBJ, filename="cube.obj")
        radish, _ = radish_client.profile("radish")
        # The profile leaves some fields to the server; those it sets are d's.
        for name, value in vars(radish).items():
            if value is not None and value != ():
                self.assertEqual(getattr(d.params, name), value, name)
        self.assert_record_shape(d)
        # A field set to 0 is that value, not "the default": spec's bins.
        bins = self.ex.describe(self.cube, params=Params(cube_cells=0, harmonic_shells=0,
                                                         pose_group=1))
        self.assertEqual((bins.params.cube_cells, bins.params.harmonic_shells), (0, 0))
        self.assert_record_shape(bins)
        self.assertLess(bins.global_part.size, d.global_part.size)

    def test_bad_mesh_is_invalid_argument(self):
        with self.assertRaises(grpc.RpcError) as caught:
            self.ex.describe(data=b"OFF\n3 1 0\n0 0 0\n", filename="bad.off")
        self.assertEqual(caught.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("OFF", caught.exception.details())
        with self.assertRaises(ValueError):
            Params(align="sideways").to_proto()

    def test_descriptors_equal_the_cli_describe_json(self):
        """The CLI's --json values, read back as float32, are the client's."""
        meshes = [self.cube]
        if os.path.isdir(SHAPES_DEV):
            meshes += [os.path.join(SHAPES_DEV, n) for n in sorted(os.listdir(SHAPES_DEV))[:3]]
        else:
            print("shapes-dev not found at %s: only the cube is compared" % SHAPES_DEV)
        for profile_name in ("radish", "paper"):
            proc = subprocess.run(
                [os.environ["RADISH_CLI_BIN"], "--extractor", self.addr, "describe",
                 "--profile", profile_name, "--json"] + meshes,
                stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=120)
            self.assertEqual(proc.returncode, 0, proc.stderr.decode())
            lines = [json.loads(line) for line in proc.stdout.decode().splitlines()]
            self.assertEqual(len(lines), len(meshes))
            params, _ = radish_client.profile(profile_name)
            batch = self.ex.describe_batch(meshes, params=params)
            for path, line, d in zip(meshes, lines, batch):
                with self.subTest(profile=profile_name, mesh=os.path.basename(path)):
                    self.assertEqual(line["id"], os.path.splitext(os.path.basename(path))[0])
                    self.assertEqual(line["version"], d.version)
                    self.assertEqual((line["triangles"], line["vertices"]),
                                     (d.facts.triangles, d.facts.vertices))
                    self.assert_record_shape(d)
                    np.testing.assert_array_equal(
                        np.array(line["global"], dtype=np.float32), d.global_part)
                    np.testing.assert_array_equal(
                        np.array(line["local"], dtype=np.float32), d.local)

    def test_describe_batch_keeps_order_and_raises_or_returns_errors(self):
        # A path, its bytes (format from the content), (name, bytes), and
        # a broken mesh in the middle.
        inputs = [self.cube, CUBE_OBJ, self.broken, ("box.obj", CUBE_OBJ), self.cube]
        out = self.ex.describe_batch(iter(inputs), errors="return")
        self.assertEqual(len(out), len(inputs))
        error = out[2]
        self.assertIsInstance(error, ItemError)
        self.assertEqual(error.code, grpc.StatusCode.INVALID_ARGUMENT)
        self.assertEqual((error.item, error.position), (self.broken, 2))
        one = self.ex.describe(self.cube)
        for i in (0, 1, 3, 4):
            self.assertEqual(out[i], one, "item %d" % i)
        with self.assertRaises(ItemError) as caught:
            self.ex.describe_batch(inputs)
        self.assertEqual((caught.exception.item, caught.exception.position),
                         (self.broken, 2))
        self.assertEqual(self.ex.describe_batch([]), [])

    def test_describe_many_answers_before_its_input_ends(self):
        """A generator input is read as the stream goes: the first answer
        arrives while the generator still waits to give its second item."""
        first_answer = threading.Event()
        seen = []

        def inputs():
            yield self.cube
            # Buffering the input before sending would wait here in vain.
            seen.append(first_answer.wait(timeout=60))
            yield self.broken
        results = []
        for item, d, err in self.ex.describe_many(inputs()):
            results.append((item, d, err))
            first_answer.set()
        self.assertEqual(seen, [True])
        self.assertEqual([r[0] for r in results], [self.cube, self.broken])
        self.assert_record_shape(results[0][1])
        self.assertIsNone(results[0][2])
        self.assertIsNone(results[1][1])
        self.assertEqual(results[1][2].code, grpc.StatusCode.INVALID_ARGUMENT)
        g, l = radish_client.as_arrays(results[0][1])
        self.assertIs(g, results[0][1].global_part)


if __name__ == "__main__":
    unittest.main()
