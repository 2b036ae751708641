"""The Python client against a real radish-extractor process.

Run by CTest with RADISH_EXTRACTOR_BIN set; uses only Debian's python3-grpcio
and python3-protobuf.
"""
import os
import socket
import subprocess
import tempfile
import time
import unittest

import grpc  # noqa: E402
import radish_client  # noqa: E402

CUBE_OBJ = b"""v -1 -1 -1\nv 1 -1 -1\nv -1 1 -1\nv 1 1 -1
v -1 -1 1\nv 1 -1 1\nv -1 1 1\nv 1 1 1
f 1 3 2\nf 2 3 4\nf 5 6 7\nf 6 8 7\nf 1 2 5\nf 2 6 5
f 3 7 4\nf 4 7 8\nf 1 5 3\nf 3 5 7\nf 2 4 6\nf 4 8 6
"""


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

    @classmethod
    def tearDownClass(cls):
        cls.proc.terminate()
        code = cls.proc.wait(timeout=15)
        if code != 0:
            raise AssertionError("radish-extractor exited %d on SIGTERM" % code)

    def test_describe_gives_the_spec_record_when_asked(self):
        params, _ = radish_client.profile("paper")
        with radish_client.Extractor(self.addr) as ex:
            d = ex.describe(data=CUBE_OBJ, filename="cube.obj", params=params)
        self.assertEqual(d.version, "radish-rd/1")
        self.assertEqual(len(getattr(d, "global")), 72)
        self.assertEqual(len(d.local), 468)
        self.assertEqual(d.facts.triangles, 12)
        self.assertAlmostEqual(d.facts.bounding_ball.radius, 3 ** 0.5, places=6)

    def test_the_default_is_the_radish_profile(self):
        with radish_client.Extractor(self.addr) as ex:
            d = ex.describe(data=CUBE_OBJ, filename="cube.obj")
            # A field set to 0 is that value, not "the default": spec's bins.
            bins = ex.describe(data=CUBE_OBJ, filename="cube.obj",
                               params=radish_client.descriptor_pb2.DescriptorParams(
                                   cube_cells=0, harmonic_shells=0, pose_group=1))
        self.assertEqual(d.params.pose_group, 48)
        self.assertEqual(d.params.align, radish_client.descriptor_pb2.ALIGNMENT_CPCA)
        self.assertEqual((len(getattr(d, "global")), len(d.local)), (310, 936))
        self.assertEqual(bins.params.cube_cells, 0)
        self.assertEqual((len(getattr(bins, "global")), len(bins.local)), (72, 936))

    def test_bad_mesh_is_invalid_argument(self):
        with radish_client.Extractor(self.addr) as ex:
            with self.assertRaises(grpc.RpcError) as caught:
                ex.describe(data=b"OFF\n3 1 0\n0 0 0\n", filename="bad.off")
        self.assertEqual(caught.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("OFF", caught.exception.details())

    def test_stream_answers_every_item(self):
        with tempfile.TemporaryDirectory() as tmp:
            good = os.path.join(tmp, "cube.obj")
            bad = os.path.join(tmp, "bad.obj")
            with open(good, "wb") as f:
                f.write(CUBE_OBJ)
            with open(bad, "wb") as f:
                f.write(b"v 0 0 0\nf 1 2 3\n")
            with radish_client.Extractor(self.addr) as ex:
                # A generator: read as the stream goes (no len() needed).
                results = {tag: (d, e) for tag, d, e in
                           ex.describe_many(p for p in [good, bad])}
                g, l = radish_client.as_arrays(results[good][0])
                self.assertEqual((g.dtype.name, g.shape, l.shape), ("float32", (310,), (936,)))
        self.assertEqual(set(results), {good, bad})
        self.assertIsNotNone(results[good][0])
        self.assertEqual(results[bad][1].code, grpc.StatusCode.INVALID_ARGUMENT.value[0])


if __name__ == "__main__":
    unittest.main()
