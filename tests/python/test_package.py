"""The installed radish_client package itself, without servers: what it
exports, its docstrings, and the typed values' conversions to protobufs.

Run by CTest with the venv python_client_install made.
"""
import inspect
import os
import unittest

import numpy as np  # noqa: E402
import radish_client  # noqa: E402
from radish_client import Descriptor, MeshFacts, Params  # noqa: E402


def public_callables():
    """(name, object) of every exported class and function and of every
    public method a class defines itself."""
    for name in radish_client.__all__:
        obj = getattr(radish_client, name)
        if inspect.isclass(obj) and obj.__module__.startswith("radish_client._proto"):
            continue
        if inspect.isclass(obj):
            yield name, obj
            for attr, member in vars(obj).items():
                if attr.startswith("_"):
                    continue
                if isinstance(member, staticmethod):
                    member = member.__func__
                if inspect.isfunction(member):
                    yield "%s.%s" % (name, attr), member
        elif inspect.isfunction(obj):
            yield name, obj


def has_example(doc):
    """An example is a block indented past the docstring's own text, whose
    indentation the closing quotes' line shows."""
    lines = doc.split("\n")
    base = len(lines[-1]) if not lines[-1].strip() else 0
    return any(line.strip() and len(line) - len(line.lstrip()) >= base + 4
               for line in lines[1:])


class PackageTest(unittest.TestCase):
    def test_it_is_installed_with_its_stubs_and_marker(self):
        here = os.path.dirname(radish_client.__file__)
        self.assertTrue(os.path.exists(os.path.join(here, "py.typed")))
        self.assertTrue(os.path.isdir(os.path.join(here, "_proto", "radish", "v1")))
        for name in radish_client.__all__:
            self.assertTrue(hasattr(radish_client, name), name)

    def test_module_docstring_shows_the_whole_workflow(self):
        doc = radish_client.__doc__
        for step in ("Extractor(", "Index(", "ingest(", "search(", "filters(",
                     "describe_batch(", "search_batch("):
            self.assertIn(step, doc)

    def test_every_public_class_and_function_has_an_example(self):
        checked = 0
        for name, obj in public_callables():
            # from_proto / to_proto convert for code that calls the stubs.
            with self.subTest(name=name):
                doc = obj.__doc__
                self.assertTrue(doc, "%s has no docstring" % name)
                if not name.endswith(("from_proto", "to_proto")):
                    self.assertTrue(has_example(doc), "%s's docstring has no example" % name)
            checked += 1
        self.assertGreater(checked, len(radish_client.__all__) // 2)

    def test_params_round_trip_through_the_proto(self):
        for params in (Params(), radish_client.profile("radish")[0],
                       radish_client.profile("paper")[0],
                       Params(align="pca", frames=("pca", "cpca"), gray_offset=0.0)):
            with self.subTest(params=params):
                proto = params.to_proto()
                self.assertEqual(Params.from_proto(proto), params)
                # None is unset on the wire; 0 is set.
                for name in ("grid", "gray_offset", "cube_cells"):
                    self.assertEqual(proto.HasField(name), getattr(params, name) is not None)

    def test_descriptor_round_trips_and_compares_by_value(self):
        g = np.linspace(0, 1, 7)
        d = Descriptor(g, [0.5, 0.25], version="radish-d2/1", params_key="pairs=8",
                       metric="l2", facts=MeshFacts(4, 2, 1.5, (0.0, 1.0, 2.0), 3.0))
        self.assertEqual((d.global_part.dtype, d.local.dtype), (np.float32, np.float32))
        back = Descriptor.from_proto(d.to_proto())
        self.assertEqual(back, d)
        np.testing.assert_array_equal(back.global_part, g.astype(np.float32))
        self.assertNotEqual(Descriptor(g, [0.5, 0.0]), Descriptor(g, [0.5, 0.25]))
        self.assertNotEqual(Descriptor(g[:3], []), Descriptor(g, []))
        self.assertIn("<7 floats>", repr(d))
        with self.assertRaises(ValueError):
            Descriptor(np.zeros((2, 3)), [])
        with self.assertRaises(ValueError):
            Descriptor(g, [], metric="cosine")


if __name__ == "__main__":
    unittest.main()
