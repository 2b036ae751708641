"""The Python client against real radish-extractor and radish-index processes.

Run by CTest with RADISH_EXTRACTOR_BIN, RADISH_INDEX_BIN and RADISH_CLI_BIN set; uses only
Debian's python3-grpcio and python3-protobuf and radish's .proto files.
"""
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import textwrap
import threading
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import grpc  # noqa: E402
import numpy as np  # noqa: E402
import radish_client  # noqa: E402
from radish_client import Descriptor, Hit, Item, ItemError, Stats  # noqa: E402
from test_extractor_client import record_sizes  # noqa: E402


def stem(path):
    """The id ingest gives a file: its name without the extension."""
    return os.path.splitext(os.path.basename(path))[0]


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
        self.assertIsInstance(stored, Item)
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
        self.assertIsInstance(top[0], Hit)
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
        stored = self.index.get("brick").descriptor
        self.assertEqual(stored.params, profile.params)
        self.assertEqual((stored.global_part.size, stored.local.size), record_sizes(stored.params))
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
        stored = self.index.get("brick").descriptor
        self.assertEqual(stored.params, params)
        self.assertEqual((stored.global_part.size, stored.local.size), record_sizes(params))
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
                self.assertEqual(err.code, grpc.StatusCode.NOT_FOUND)
                self.assertEqual((err.item, err.position), ("no-such-model", 2))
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
            np.testing.assert_array_equal(g[row], stored.descriptor.global_part)
            np.testing.assert_array_equal(l[row], stored.descriptor.local)
            self.assertEqual(item["metadata"]["path"], stored.metadata["path"])
            self.assertEqual(item["facts"]["triangles"], stored.descriptor.facts.triangles)

    def test_list_pages_through_every_item(self):
        self.ingest_all()
        ids = [item.id for item in self.index.list(page=2)]
        self.assertEqual(ids, sorted(MESHES))
        first = list(self.index.list(limit=3, page=2))
        self.assertEqual([i.id for i in first], sorted(MESHES)[:3])
        self.assertEqual((first[0].descriptor.global_part.size, first[0].descriptor.local.size),
                         (0, 0))
        rest = list(self.index.list(after=first[-1].id, with_descriptors=True))
        self.assertEqual([i.id for i in rest], sorted(MESHES)[3:])
        for item in rest:
            self.assertIsInstance(item, Item)
            self.assertEqual(item, self.index.get(item.id))

    def test_filtered_search_with_payloads(self):
        boxes = {"cube", "slab", "beam", "brick"}
        outcome = radish_client.ingest(
            self.extractor, self.index, self.paths,
            tags=lambda p: {"kind": "box" if stem(p) in boxes else "solid"})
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
            self.assertEqual(self.index.get(i), want)  # ids, every value, facts, payload

    def test_stats_equal_the_cli_stats_json(self):
        self.ingest_all()
        stats = self.index.stats()
        self.assertIsInstance(stats, Stats)
        self.assertEqual(stats.count, len(MESHES))
        self.assertEqual(stats.count, len(list(self.index.list())))
        code, out = self.cli("stats", "--json")
        self.assertEqual(code, 0, out)
        cli = json.loads(out.splitlines()[0])
        # What no background work changes between the two reads.
        for name in ("count", "descriptor_version", "max_global", "max_local",
                     "normalisers_approximate", "normalisers_stale", "max_k", "data_dir",
                     "recovery"):
            self.assertEqual(getattr(stats, name), cli[name], name)
        self.assertEqual(stats.params_key, cli["params"])
        self.assertGreater(stats.max_global, 0.0)
        self.assertEqual(stats.data_dir, os.path.join(self.tmp, "data"))
        p = stats.profile
        self.assertEqual((p.name, p.descriptor_kind, p.weight_local, p.context_k),
                         (cli["profile"]["name"], cli["profile"]["descriptor_kind"],
                          cli["profile"]["weight_local"], cli["profile"]["context_k"]))
        self.assertEqual((p.descriptor_version, p.params_key),
                         (stats.descriptor_version, stats.params_key))
        self.assertEqual(p.params, self.index.describe_params())
        self.assertEqual(stats.params, self.index.get("cube").descriptor.params)

    def test_an_empty_index_has_no_profile(self):
        stats = self.index.stats()
        self.assertEqual((stats.count, stats.descriptor_version, stats.profile), (0, "", None))
        self.assertIsNone(self.index.describe_params())
        self.assertIsNone(self.index.descriptor_kind())

    def test_descriptor_insert_get_round_trip(self):
        params = self.index.describe_params()  # None: a new index takes the default
        described = self.extractor.describe(self.paths[0], params=params)
        # From numpy arrays alone, with the profile's params: what a caller
        # who computed G and L elsewhere would insert.
        g = described.global_part.astype(np.float64) * 0.5
        l = described.local.copy()
        made = Descriptor(g, l, params=described.params)
        self.assertEqual(made.global_part.dtype, np.float32)
        answers = self.index.insert([("described", described, {"from": "extractor"}),
                                     Item("made", made, {"from": "numpy"})])
        self.assertEqual(answers, [("described", None), ("made", None)])
        got = self.index.get("described")
        self.assertEqual(got.descriptor, described)  # every value and field
        self.assertEqual(got.metadata, {"from": "extractor"})
        got = self.index.get("made")
        np.testing.assert_array_equal(got.descriptor.global_part, g.astype(np.float32))
        np.testing.assert_array_equal(got.descriptor.local, l)
        self.assertEqual(got.descriptor, made)
        # A wrong size is the index's to refuse, named.
        short = Descriptor(g[:-1], l, params=described.params)
        (item_id, error), = self.index.insert([("short", short)])
        self.assertEqual(error.code, grpc.StatusCode.INVALID_ARGUMENT)
        self.assertEqual(self.index.stats().count, 2)

    def test_search_batch_equals_one_search_per_query(self):
        self.ingest_all()
        params = self.index.describe_params()
        queries = ["cube", self.extractor.describe(self.paths[3], params=params), "beam"]
        batch = self.index.search_batch(iter(queries), k=4, with_payload=True)
        self.assertEqual(len(batch), len(queries))
        for q, hits in zip(queries, batch):
            by_id = isinstance(q, str)
            one = list(self.index.search(record=None if by_id else q, id=q if by_id else None,
                                         k=4, with_payload=True))
            self.assertEqual(hits, one)
            self.assertEqual(len(hits), 4)
        with self.assertRaises(ItemError) as caught:
            self.index.search_batch(["cube", "no-such-model", "beam"], k=2)
        self.assertEqual((caught.exception.code, caught.exception.position),
                         (grpc.StatusCode.NOT_FOUND, 1))
        out = self.index.search_batch(["cube", "no-such-model", "beam"], k=2,
                                      errors="return")
        self.assertEqual([h.id for h in out[0]], [h.id for h in batch[0][:2]])
        self.assertIsInstance(out[1], ItemError)
        self.assertEqual(out[2][0].id, "beam")

    def test_streams_answer_before_their_input_ends(self):
        """insert_stream and search_many read generators as the stream goes:
        each first answer arrives while the generator waits to go on."""
        records = self.extractor.describe_batch(self.paths[:2])
        ids = [stem(p) for p in self.paths[:2]]

        def waiting(first_items, rest, answered, seen):
            yield from first_items
            # Buffering the input before sending would wait here in vain.
            seen.append(answered.wait(timeout=60))
            yield from rest
        answered, seen = threading.Event(), []
        acks = []
        for ack in self.index.insert_stream(waiting([(ids[0], records[0])],
                                                    [(ids[1], records[1])], answered, seen)):
            acks.append(ack)
            answered.set()
        self.assertEqual(seen, [True])
        self.assertEqual(acks, [(ids[0], None), (ids[1], None)])
        answered, seen = threading.Event(), []
        answers = []
        for query, hits, err in self.index.search_many(
                waiting([ids[1]], [records[0]], answered, seen), k=2):
            answers.append(hits[0].id if hits else err)
            answered.set()
        self.assertEqual(seen, [True])
        self.assertEqual(answers, [ids[1], ids[0]])

    def test_ingest_takes_a_folder(self):
        os.makedirs(os.path.join(self.tmp, "sub"))
        shutil.move(self.paths[0], os.path.join(self.tmp, "sub"))
        with open(os.path.join(self.tmp, "notes.txt"), "w") as f:
            f.write("not a mesh")
        found = radish_client.mesh_files(self.tmp)
        self.assertEqual(sorted(stem(p) for p in found), sorted(MESHES))
        outcome = radish_client.ingest(self.extractor, self.index, self.tmp)
        self.assertEqual(set(outcome), set(found))
        self.assertEqual([e for e in outcome.values() if e is not None], [])
        self.assertEqual(self.index.stats().count, len(MESHES))

    def test_the_readme_python_example_runs(self):
        """README.md's Python block, run as written against these services
        (their addresses put in), over a models/ folder and a chair2.obj."""
        readme = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                              "README.md")
        with open(readme) as f:
            text = f.read()
        blocks = text.split("```python\n")
        self.assertEqual(len(blocks), 2, "README.md should hold one Python example")
        code = blocks[1].split("```")[0]
        self.assertIn("127.0.0.1:50051", code)
        code = (code.replace("127.0.0.1:50051", self.extractor_addr)
                .replace("127.0.0.1:50052", self.index_addr))
        work = os.path.join(self.tmp, "readme")
        os.makedirs(os.path.join(work, "models"))
        names = {"chair": "brick", "table": "slab", "lamp": "tetrahedron"}
        for name, mesh in names.items():
            with open(os.path.join(work, "models", name + ".obj"), "wb") as f:
                f.write(MESHES[mesh])
        with open(os.path.join(work, "chair2.obj"), "wb") as f:
            f.write(MESHES["brick"])
        proc = subprocess.run([sys.executable, "-c", code], cwd=work, timeout=120,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self.assertEqual(proc.returncode, 0, proc.stderr.decode())
        lines = proc.stdout.decode().splitlines()
        profile = self.index.profile()
        record = self.index.get("chair").descriptor
        self.assertEqual(lines[0], "%d %s" % (len(names), profile.name))
        self.assertEqual(lines[1], "%s %s" % (record.global_part.shape, record.local.shape))
        ranked = [line.split() for line in lines[2:]]
        self.assertEqual([r[:2] for r in ranked[:1]], [["1", "chair"]])
        self.assertEqual(len(ranked), len(names))
        self.assertEqual(self.index.get("lamp").metadata["source"], "mine")

    def test_the_package_docstring_example_runs(self):
        """radish_client's module docstring example, run as written against
        these services, over models/<class>/ folders and a query mesh."""
        doc = radish_client.__doc__.split("\n")
        start = next(i for i, line in enumerate(doc) if line.startswith("    import "))
        end = next(i for i in range(start, len(doc))
                   if doc[i].strip() and not doc[i].startswith("    "))
        code = textwrap.dedent("\n".join(doc[start:end]))
        code = (code.replace("127.0.0.1:50051", self.extractor_addr)
                .replace("127.0.0.1:50052", self.index_addr))
        work = os.path.join(self.tmp, "docstring")
        files = {"models/chair/chair.obj": "brick", "models/sofa/sofa.obj": "slab",
                 "models/lamp/lamp.obj": "tetrahedron", "query.obj": "brick",
                 "a.obj": "beam", "b.obj": "octahedron"}
        for name, mesh in files.items():
            os.makedirs(os.path.dirname(os.path.join(work, name)), exist_ok=True)
            with open(os.path.join(work, name), "wb") as f:
                f.write(MESHES[mesh])
        # What the example leaves in its variables, printed after it.
        code += "\nprint(repr([h.id for h in chairs]), repr([[h.id for h in t] for t in top]))\n"
        proc = subprocess.run([sys.executable, "-c", code], cwd=work, timeout=120,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self.assertEqual(proc.returncode, 0, proc.stderr.decode())
        lines = proc.stdout.decode().splitlines()
        self.assertEqual(lines[0], "{}")  # no failures
        self.assertEqual(lines[1], "3 radish")
        self.assertEqual(self.index.get("sofa").metadata["cls"], "sofa")
        chairs, top = lines[-1].split("] ", 1)
        self.assertEqual(sorted(eval(chairs + "]")), ["chair", "sofa"])
        params = self.index.describe_params()
        want = [next(self.index.search(record=self.extractor.describe(
            os.path.join(work, name), params=params), k=1)).id for name in ("a.obj", "b.obj")]
        self.assertEqual([t[0] for t in eval(top)], want + ["chair"])

    def test_bad_item_is_an_item_error_and_stores_nothing(self):
        self.ingest_all()
        record = self.index.get("cube").descriptor
        answers = self.index.insert([("", record), ("cube", record)])
        self.assertEqual([i for i, _ in answers], ["", "cube"])
        by_id = dict(answers)
        # The empty id is refused; "cube" is already stored and upsert is off.
        self.assertIsInstance(by_id[""], ItemError)
        self.assertEqual(by_id[""].code, grpc.StatusCode.INVALID_ARGUMENT)
        self.assertEqual(radish_client.error_reason(by_id[""]),
                         radish_client.error_reason_pb2.INVALID_ID)
        self.assertEqual(by_id[""].reason, radish_client.error_reason_pb2.INVALID_ID)
        self.assertEqual(by_id["cube"].code, grpc.StatusCode.ALREADY_EXISTS)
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
