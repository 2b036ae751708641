"""radish-client: the Python client of radish-extractor and radish-index.

    pip install ./clients/python      # Debian 12: python3-grpcio, python3-protobuf,
                                      # python3-numpy

The gRPC stubs are generated from radish's .proto files (../../proto, or
$RADISH_PROTO_DIR) when the package is built, with the system's protoc and
grpc_python_plugin (Debian's protobuf-compiler-grpc), into
radish_client/_proto; nothing generated is committed.
"""
import os
import re
import shutil
import subprocess

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = os.path.dirname(os.path.abspath(__file__))
PROTOS = ["radish/v1/descriptor.proto", "radish/v1/error_reason.proto",
          "radish/v1/item_error.proto", "radish/v1/extractor.proto",
          "radish/v1/index.proto"]


def proto_dir():
    return os.environ.get("RADISH_PROTO_DIR") or os.path.join(HERE, "..", "..", "proto")


def version():
    """The project's VERSION, from the top-level CMakeLists.txt."""
    cmake = os.path.join(HERE, "..", "..", "CMakeLists.txt")
    try:
        with open(cmake) as f:
            m = re.search(r"project\(radish VERSION ([0-9.]+)", f.read())
        return m.group(1) if m else "0.0.0"
    except OSError:
        return "0.0.0"


class BuildWithStubs(build_py):
    """build_py that also writes the stubs into radish_client/_proto."""

    def run(self):
        super().run()
        protoc = shutil.which("protoc")
        plugin = shutil.which("grpc_python_plugin")
        if protoc is None or plugin is None:
            raise RuntimeError("building radish-client needs protoc and "
                               "grpc_python_plugin: apt-get install protobuf-compiler-grpc")
        root = os.path.abspath(proto_dir())
        out = os.path.join(self.build_lib, "radish_client", "_proto")
        os.makedirs(out, exist_ok=True)
        subprocess.check_call(
            [protoc, "-I" + root, "--python_out=" + out, "--grpc_python_out=" + out,
             "--plugin=protoc-gen-grpc_python=" + plugin]
            + [os.path.join(root, p) for p in PROTOS])
        # The generated modules import each other as `radish.v1`; inside the
        # package they are radish_client._proto.radish.v1.
        for folder in (out, os.path.join(out, "radish"), os.path.join(out, "radish", "v1")):
            open(os.path.join(folder, "__init__.py"), "a").close()
        v1 = os.path.join(out, "radish", "v1")
        for name in os.listdir(v1):
            if not name.endswith(".py"):
                continue
            path = os.path.join(v1, name)
            with open(path) as f:
                text = f.read()
            text = text.replace("from radish.v1 import",
                                "from radish_client._proto.radish.v1 import")
            with open(path, "w") as f:
                f.write(text)


setup(
    name="radish-client",
    version=version(),
    description="Client of radish, the 3D shape search service",
    packages=["radish_client"],
    package_data={"radish_client": ["py.typed"]},
    python_requires=">=3.9",
    install_requires=["grpcio", "protobuf", "numpy"],
    cmdclass={"build_py": BuildWithStubs},
)
