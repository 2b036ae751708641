"""The Python client against real radish-extractor and radish-index processes.

Run by CTest with RADISH_EXTRACTOR_BIN, RADISH_INDEX_BIN and RADISH_CLI_BIN set; uses only
Debian's python3-grpcio and python3-protobuf and radish's .proto files.
"""
import os
import shutil
import signal
import socket
import subprocess
import tempfile
import unittest

import grpc  # noqa: E402
import radish_client  # noqa: E402


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def box_obj(sx, sy, sz):
    """An axis-aligned box sx x sy x sz as a closed, outward-facing OBJ."""
    v = [(x * sx, y * sy, z * sz) for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)]
    # Vertex i has x = i>>2, y = (i>>1)&1, z = i&1 (1-based below).
    quads = [(1, 2, 4, 3), (5, 7, 8, 6),   # x-, x+
             (1, 5, 6, 2), (3, 4, 8, 7),   # y-, y+
             (1, 3, 7, 5), (2, 6, 8, 4)]   # z-, z+
    faces = []
    for a, b, c, d in quads:
        faces += [(a, b, c), (a, c, d)]
    return obj(v, faces)


def tetrahedron_obj():
    v = [(1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)]
    return obj(v, [(1, 2, 3), (1, 4, 2), (1, 3, 4), (2, 4, 3)])


def octahedron_obj():
    v = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    faces = [(1, 3, 5), (3, 2, 5), (2, 4, 5), (4, 1, 5),
             (3, 1, 6), (2, 3, 6), (4, 2, 6), (1, 4, 6)]
    return obj(v, faces)


def obj(vertices, faces):
    lines = ["v %g %g %g" % p for p in vertices] + ["f %d %d %d" % f for f in faces]
    return ("\n".join(lines) + "\n").encode()


MESHES = {
    "cube": box_obj(1, 1, 1),
    "slab": box_obj(2, 2, 0.5),
    "beam": box_obj(4, 1, 1),
    "brick": box_obj(3, 2, 1),
    "tetrahedron": tetrahedron_obj(),
    "octahedron": octahedron_obj(),
}


def start(argv, name, log_dir):
    log = open(os.path.join(log_dir, name + ".log"), "wb")
    proc = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT)
    proc.log = log
    return proc


def wait_ready(addr, proc, name):
    channel = grpc.insecure_channel(addr)
    try:
        grpc.channel_ready_future(channel).result(timeout=20)
    except grpc.FutureTimeoutError:
        raise AssertionError("%s did not listen on %s (exit %r)" % (name, addr, proc.poll()))
    finally:
        channel.close()


class IndexClientTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="py-index-")
        self.procs = {}
        self.extractor_addr = "127.0.0.1:%d" % free_port()
        self.index_addr = "127.0.0.1:%d" % free_port()
        self.procs["radish-extractor"] = start(
            [os.environ["RADISH_EXTRACTOR_BIN"], "--listen=" + self.extractor_addr,
             "--workers=1", "--renderer=cpu"], "extractor", self.tmp)
        self.procs["radish-index"] = start(
            [os.environ["RADISH_INDEX_BIN"], "--listen", self.index_addr,
             "--data", os.path.join(self.tmp, "data"), "--workers=2"], "index", self.tmp)
        for name, addr in (("radish-extractor", self.extractor_addr),
                           ("radish-index", self.index_addr)):
            wait_ready(addr, self.procs[name], name)
        self.extractor = radish_client.Extractor(self.extractor_addr)
        self.index = radish_client.Index(self.index_addr)
        self.paths = []
        for name, data in MESHES.items():
            path = os.path.join(self.tmp, name + ".obj")
            with open(path, "wb") as f:
                f.write(data)
            self.paths.append(path)

    def tearDown(self):
        self.extractor.close()
        self.index.close()
        codes = {}
        for name, proc in self.procs.items():
            proc.send_signal(signal.SIGTERM)
        for name, proc in self.procs.items():
            try:
                codes[name] = proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                codes[name] = "killed after 20 s"
            proc.log.close()
        failed = {n: c for n, c in codes.items() if c != 0}
        if failed:
            logs = {n: open(os.path.join(self.tmp, n.split("-")[1] + ".log"), "rb").read()[-2000:]
                    for n in failed}
            shutil.rmtree(self.tmp, ignore_errors=True)
            raise AssertionError("on SIGTERM: %r\n%r" % (failed, logs))
        shutil.rmtree(self.tmp, ignore_errors=True)

    def ingest_all(self):
        outcome = radish_client.ingest(self.extractor, self.index, self.paths)
        self.assertEqual(set(outcome), set(self.paths))
        self.assertEqual({p: e for p, e in outcome.items() if e is not None}, {})
        self.assertEqual(self.index.stats().count, len(MESHES))

    def assert_ranked(self, results, first):
        self.assertEqual(len(results), len(MESHES))
        self.assertEqual([r.rank for r in results], list(range(1, len(MESHES) + 1)))
        self.assertEqual(results[0].id, first)
        self.assertEqual(results[0].distance, 0.0)
        distances = [r.distance for r in results]
        self.assertEqual(distances, sorted(distances))
        self.assertGreater(distances[1], 0.0, "another shape ties %s" % first)
        self.assertEqual(set(r.id for r in results), set(MESHES))

    def test_ingest_then_search_by_descriptor_and_by_id(self):
        self.ingest_all()
        stats = self.index.stats()
        self.assertEqual(stats.descriptor_version, "radish-rd/1")

        stored = self.index.get("brick")
        self.assertEqual(stored.id, "brick")
        self.assertEqual(stored.metadata["path"], os.path.join(self.tmp, "brick.obj"))

        query = self.extractor.describe(os.path.join(self.tmp, "brick.obj"),
                                        params=self.index.describe_params())
        for exact in (True, False):
            with self.subTest(by="descriptor", exact=exact):
                self.assert_ranked(list(self.index.search(record=query, k=10, exact=exact)),
                                   "brick")
            with self.subTest(by="id", exact=exact):
                self.assert_ranked(list(self.index.search(id="tetrahedron", k=10, exact=exact)),
                                   "tetrahedron")

        top = list(self.index.search(id="cube", k=2))
        self.assertIsInstance(top[0], radish_client.Hit)
        self.assertEqual([r.rank for r in top], [1, 2])
        self.assertEqual(top[0].id, "cube")

    def cli(self, *args):
        """Runs the radish CLI against this test's services; (code, stdout)."""
        proc = subprocess.run(
            [os.environ["RADISH_CLI_BIN"], "--extractor", self.extractor_addr,
             "--index", self.index_addr] + list(args),
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=120)
        return proc.returncode, proc.stdout.decode() + proc.stderr.decode()

    def test_an_index_filled_by_the_cli_defaults_needs_no_profile_anywhere(self):
        code, out = self.cli("ingest", self.tmp)
        self.assertEqual(code, 0, out)
        profile = self.index.profile()
        self.assertIsNotNone(profile)
        self.assertEqual(profile.name, "radish")
        self.assertEqual((profile.weight_local, profile.context_k), (0.6, 20))
        self.assertIn("poses=48", profile.params_key)
        stored = self.index.get("brick").record
        self.assertEqual((len(getattr(stored, "global")), len(stored.local)), (310, 936))
        # Python: no profile argument; the servers' default is the same.
        for params in (self.index.describe_params(), None):
            query = self.extractor.describe(os.path.join(self.tmp, "brick.obj"),
                                            params=params)
            self.assert_ranked(list(self.index.search(record=query, k=10)), "brick")
        self.assert_ranked(list(self.index.search(id="cube", k=10)), "cube")
        # The CLI: no flags, and it says how it ranked.
        code, out = self.cli("query", os.path.join(self.tmp, "beam.obj"), "-k", "3")
        self.assertEqual(code, 0, out)
        self.assertIn("contextual over k = 20 neighbours", out)
        self.assertIn("beam", out.splitlines()[2])

    def test_a_paper_index_end_to_end(self):
        params, knobs = radish_client.profile("paper")
        self.assertEqual(knobs, {"weight_local": 0.5, "context_k": 0})
        outcome = radish_client.ingest(self.extractor, self.index, self.paths,
                                       params=params)
        self.assertEqual({p: e for p, e in outcome.items() if e is not None}, {})
        self.assertEqual(self.index.profile().name, "paper")
        self.assertEqual(self.index.stats().params_key,
                         "bin=30,grid=3,offset=0,width=256,align=none,views=13")
        stored = self.index.get("brick").record
        self.assertEqual((len(getattr(stored, "global")), len(stored.local)), (72, 468))
        # Later ingests and queries take the index's profile unasked.
        more = os.path.join(self.tmp, "more")
        os.makedirs(more)
        shutil.copy(os.path.join(self.tmp, "cube.obj"), os.path.join(more, "cube2.obj"))
        outcome = radish_client.ingest(self.extractor, self.index,
                                       [os.path.join(more, "cube2.obj")])
        self.assertEqual(list(outcome.values()), [None])
        query = self.extractor.describe(os.path.join(self.tmp, "brick.obj"),
                                        params=self.index.describe_params())
        results = list(self.index.search(record=query, k=10))
        self.assertEqual(results[0].id, "brick")
        # The servers' defaults (radish) are another identity: refused, named.
        with self.assertRaises(grpc.RpcError) as caught:
            list(self.index.search(record=self.extractor.describe(
                os.path.join(self.tmp, "cube.obj")), k=3))
        self.assertEqual(caught.exception.code(), grpc.StatusCode.FAILED_PRECONDITION)
        self.assertEqual(radish_client.error_reason(caught.exception),
                         radish_client.error_reason_pb2.IDENTITY_MISMATCH)
        with self.assertRaises(ValueError):
            radish_client.profile("fast")

    def test_search_many_answers_each_query_in_order(self):
        self.ingest_all()
        brick = self.extractor.describe(os.path.join(self.tmp, "brick.obj"),
                                        params=self.index.describe_params())

        def queries():  # a generator: read as the stream goes
            yield "cube"
            yield brick
            yield "no-such-model"
            yield "slab"
        answers = list(self.index.search_many(queries(), k=3))
        self.assertEqual([q if isinstance(q, str) else "brick" for q, _, _ in answers],
                         ["cube", "brick", "no-such-model", "slab"])
        for (q, hits, err), first in zip(answers, ["cube", "brick", None, "slab"]):
            if first is None:
                self.assertIsNone(hits)
                self.assertEqual(err.code, grpc.StatusCode.NOT_FOUND.value[0])
            else:
                self.assertIsNone(err)
                self.assertEqual([h.rank for h in hits], [1, 2, 3])
                self.assertEqual(hits[0].id, first)

    def test_an_export_is_what_numpy_reads(self):
        import json
        import numpy as np
        self.ingest_all()
        out = os.path.join(self.tmp, "export")
        code, text = self.cli("export", "--out", out)
        self.assertEqual(code, 0, text)
        with open(os.path.join(out, "manifest.json")) as f:
            manifest = json.load(f)
        self.assertEqual(manifest["format"], "radish-export/1")
        self.assertEqual(manifest["count"], len(MESHES))
        g = np.load(os.path.join(out, "g.npy"), mmap_mode="r")
        l = np.load(os.path.join(out, "l.npy"), mmap_mode="r")
        with open(os.path.join(out, "items.jsonl")) as f:
            items = [json.loads(line) for line in f]
        self.assertEqual(g.shape, (len(MESHES), manifest["g_size"]))
        self.assertEqual(l.shape, (len(MESHES), manifest["l_size"]))
        self.assertEqual(g.dtype, np.float32)
        self.assertEqual([i["id"] for i in items], sorted(MESHES))
        for row, item in enumerate(items):
            stored = self.index.get(item["id"])
            np.testing.assert_array_equal(g[row], np.array(getattr(stored.record, "global"),
                                                           dtype=np.float32))
            np.testing.assert_array_equal(l[row], np.array(stored.record.local,
                                                           dtype=np.float32))
            self.assertEqual(item["metadata"]["path"], stored.metadata["path"])
            self.assertEqual(item["facts"]["triangles"], stored.record.facts.triangles)

    def test_list_pages_through_every_item(self):
        self.ingest_all()
        ids = [item.id for item in self.index.list(page=2)]
        self.assertEqual(ids, sorted(MESHES))
        first = list(self.index.list(limit=3, page=2))
        self.assertEqual([i.id for i in first], sorted(MESHES)[:3])
        self.assertEqual(len(getattr(first[0].record, "global")), 0)
        rest = list(self.index.list(after=first[-1].id, with_descriptors=True))
        self.assertEqual([i.id for i in rest], sorted(MESHES)[3:])
        self.assertGreater(len(getattr(rest[0].record, "global")), 0)

    def test_filtered_search_with_payloads(self):
        boxes = {"cube", "slab", "beam", "brick"}
        outcome = radish_client.ingest(
            self.extractor, self.index, self.paths,
            tags=lambda p: {"kind": "box" if radish_client._stem(p) in boxes else "solid"})
        self.assertEqual({p: e for p, e in outcome.items() if e is not None}, {})
        every = [r.id for r in self.index.search(id="tetrahedron", k=10, exact=True)]
        hits = list(self.index.search(id="tetrahedron", k=3, with_payload=True,
                                      filters=radish_client.filters(kind="box")))
        self.assertEqual([h.id for h in hits], [i for i in every if i in boxes][:3])
        for h in hits:
            self.assertEqual(h.metadata["kind"], "box")
            self.assertTrue(h.metadata["path"].endswith(h.id + ".obj"))
        either = list(self.index.search(id="cube", k=10, filters=radish_client.filters(
            kind=["box", "solid"])))
        self.assertEqual(len(either), len(MESHES))

    def test_a_python_export_is_what_radish_import_loads(self):
        self.ingest_all()
        out = os.path.join(self.tmp, "py-export")
        self.assertEqual(radish_client.export(self.index, out), len(MESHES))
        before = {i: self.index.get(i) for i in MESHES}
        self.assertEqual(self.index.delete(list(MESHES)), len(MESHES))
        code, text = self.cli("import", out)
        self.assertEqual(code, 0, text)
        for i, want in before.items():
            got = self.index.get(i)
            self.assertEqual(list(getattr(got.record, "global")),
                             list(getattr(want.record, "global")))
            self.assertEqual(list(got.record.local), list(want.record.local))
            self.assertEqual(dict(got.metadata), dict(want.metadata))
            self.assertEqual(got.record.facts, want.record.facts)

    def test_bad_item_is_an_item_error_and_stores_nothing(self):
        self.ingest_all()
        record = self.index.get("cube").record
        answers = self.index.insert([("", record), ("cube", record)])
        errors = [e for _, e in answers]
        self.assertEqual(len(answers), 2)
        codes = sorted(e.code for e in errors if e is not None)
        # The empty id is refused; "cube" is already stored and upsert is off.
        self.assertEqual(codes, sorted([grpc.StatusCode.INVALID_ARGUMENT.value[0],
                                        grpc.StatusCode.ALREADY_EXISTS.value[0]]))
        by_id = dict(answers)
        self.assertEqual(by_id[""].code, grpc.StatusCode.INVALID_ARGUMENT.value[0])
        self.assertEqual(radish_client.error_reason(by_id[""]),
                         radish_client.error_reason_pb2.INVALID_ID)
        self.assertEqual(by_id["cube"].code, grpc.StatusCode.ALREADY_EXISTS.value[0])
        self.assertEqual(radish_client.error_reason(by_id["cube"]),
                         radish_client.error_reason_pb2.REASON_UNSPECIFIED)
        self.assertEqual(self.index.stats().count, len(MESHES))

        with self.assertRaises(grpc.RpcError) as caught:
            self.index.get("no-such-model")
        self.assertEqual(caught.exception.code(), grpc.StatusCode.NOT_FOUND)
        self.assertEqual(radish_client.error_reason(caught.exception),
                         radish_client.error_reason_pb2.REASON_UNSPECIFIED)


if __name__ == "__main__":
    unittest.main()
