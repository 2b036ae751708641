"""The files under deploy/ against each other and against the built services.

Run by CTest with RADISH_EXTRACTOR_BIN, RADISH_INDEX_BIN and RADISH_SOURCE_DIR
set. Each check is run on the real files (they must pass) and on copies broken
in one place (the check must catch it), so a check that cannot fail fails here.
"""
import copy
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import deploy_checks as checks  # noqa: E402

SOURCE_DIR = os.environ.get(
    "RADISH_SOURCE_DIR", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
DEPLOY_DIR = os.path.join(SOURCE_DIR, "deploy")
# Mesa's drivers are loaded with dlopen, so ldd never shows them.
DLOPENED_PACKAGES = ("libegl-mesa0", "libgl1-mesa-dri")


def read(*parts):
    with open(os.path.join(*parts)) as f:
        return f.read()


def service_facts(env_var, name):
    binary = os.environ.get(env_var)
    if binary is None:
        raise unittest.SkipTest("%s is not set to a built %s" % (env_var, name))
    if not os.access(binary, os.X_OK):
        raise AssertionError("%s=%s is not executable" % (env_var, binary))
    out = subprocess.run([binary, "--help"], capture_output=True, text=True, timeout=30)
    if out.returncode != 0:
        raise AssertionError("%s --help exits %d" % (binary, out.returncode))
    facts = checks.ServiceFacts(name, out.stdout + out.stderr)
    if facts.port is None or "listen" not in facts.flags:
        raise AssertionError("%s --help shows no --listen default:\n%s" % (binary, out.stdout))
    return binary, facts


class Services:
    """The two binaries' facts, read once."""
    loaded = None

    @classmethod
    def get(cls):
        if cls.loaded is None:
            cls.loaded = (service_facts("RADISH_EXTRACTOR_BIN", "radish-extractor"),
                          service_facts("RADISH_INDEX_BIN", "radish-index"),
                          checks.drain_seconds(SOURCE_DIR))
        return cls.loaded


class SystemdUnitsTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        (cls.ext_bin, cls.ext), (cls.idx_bin, cls.idx), cls.drain = Services.get()
        cls.ext_unit = read(DEPLOY_DIR, "systemd", "radish-extractor.service")
        cls.idx_unit = read(DEPLOY_DIR, "systemd", "radish-index.service")

    def extractor_problems(self, text):
        return checks.check_extractor_unit(text, self.ext, self.drain)

    def index_problems(self, text):
        return checks.check_unit(text, self.idx, self.drain, state_directory="radish-index")

    def test_units_are_sandboxed_and_match_the_services(self):
        self.assertEqual(self.extractor_problems(self.ext_unit), [])
        self.assertEqual(self.index_problems(self.idx_unit), [])

    def test_a_port_changed_in_the_unit_only_is_caught(self):
        text = self.ext_unit.replace("127.0.0.1:%d" % self.ext.port,
                                     "127.0.0.1:%d" % (self.ext.port + 10))
        self.assertTrue(any("--listen" in p for p in self.extractor_problems(text)))

    def test_a_missing_sandbox_setting_is_caught(self):
        for key in ("DynamicUser", "ProtectSystem", "NoNewPrivileges", "KillSignal"):
            text = re.sub(r"^%s=.*$" % key, "", self.idx_unit, flags=re.M)
            self.assertTrue(any(p.startswith(key) for p in self.index_problems(text)), key)

    def test_a_stop_timeout_within_the_drain_is_caught(self):
        text = re.sub(r"^TimeoutStopSec=.*$", "TimeoutStopSec=%ds" % int(self.drain),
                      self.idx_unit, flags=re.M)
        self.assertTrue(any("TimeoutStopSec" in p for p in self.index_problems(text)))

    def test_memory_deny_write_execute_on_the_extractor_is_caught(self):
        text = self.ext_unit.replace("[Service]\n", "[Service]\nMemoryDenyWriteExecute=yes\n")
        self.assertTrue(any("llvmpipe" in p for p in self.extractor_problems(text)))

    def test_index_data_outside_the_state_directory_is_caught(self):
        text = self.idx_unit.replace("--data /var/lib/radish-index", "--data /srv/radish")
        self.assertTrue(any("state directory" in p for p in self.index_problems(text)))

    def test_an_unknown_flag_is_caught(self):
        text = self.idx_unit.replace("--data /var/lib/radish-index",
                                     "--data /var/lib/radish-index --dta x", 1)
        self.assertIn("ExecStart: radish-index has no flag --dta", self.index_problems(text))

    def test_an_active_credential_is_caught(self):
        text = self.idx_unit.replace("#LoadCredential=tls.crt", "LoadCredential=tls.crt", 1)
        self.assertTrue(any("LoadCredential" in p for p in self.index_problems(text)))

    def verify(self, units):
        """systemd-analyze verify on {file name: text}; (rc, output)."""
        tool = shutil.which("systemd-analyze")
        if tool is None:
            self.skipTest("systemd-analyze is not installed (Debian package systemd): "
                          "the units are not verified")
        with tempfile.TemporaryDirectory() as d:
            paths = []
            for name, text in units.items():
                paths.append(os.path.join(d, name))
                with open(paths[-1], "w") as f:
                    f.write(text)
            out = subprocess.run([tool, "verify"] + paths, capture_output=True, text=True,
                                 timeout=60)
        return out.returncode, out.stdout + out.stderr

    def test_systemd_analyze_verifies_both_units(self):
        rc, output = self.verify({
            "radish-extractor.service": checks.exec_start_for(self.ext_unit, self.ext_bin),
            "radish-index.service": checks.exec_start_for(self.idx_unit, self.idx_bin)})
        # verify also warns (exit 0) about unknown keys and bad values.
        ours = [l for l in output.splitlines() if "radish-" in l]
        self.assertEqual((rc, ours), (0, []), output)

    def test_systemd_analyze_rejects_broken_units(self):
        rc, _ = self.verify({"radish-index.service":
                             checks.exec_start_for(self.idx_unit, "/nonexistent/radish-index")})
        self.assertNotEqual(rc, 0)
        text = checks.exec_start_for(self.idx_unit, self.idx_bin).replace(
            "PrivateTmp=yes", "PrivateTmp=perhaps")
        rc, output = self.verify({"radish-index.service": text})
        self.assertIn("radish-index.service", output)
        self.assertIn("perhaps", output)


class KubernetesManifestsTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        (_, cls.ext), (_, cls.idx), cls.drain = Services.get()
        cls.dir = os.path.join(DEPLOY_DIR, "k8s")
        cls.texts = {f: read(cls.dir, f) for f in sorted(os.listdir(cls.dir))
                     if f.endswith((".yaml", ".yml"))}

    def problems(self, texts=None):
        texts = self.texts if texts is None else texts
        files = {f: [d for d in yaml.safe_load_all(t) if d is not None] for f, t in texts.items()}
        return checks.check_kubernetes(files, self.ext, self.idx, self.drain)

    def edited(self, fname, old, new):
        self.assertIn(old, self.texts[fname])
        texts = dict(self.texts)
        texts[fname] = texts[fname].replace(old, new, 1)
        return texts

    def test_every_yaml_file_parses(self):
        self.assertGreaterEqual(len(self.texts), 6)
        for fname, text in self.texts.items():
            self.assertTrue(list(yaml.safe_load_all(text)), fname)

    def test_manifests_agree_with_each_other_and_the_services(self):
        self.assertEqual(self.problems(), [])

    def test_a_container_port_changed_in_one_place_is_caught(self):
        port = self.ext.port
        texts = self.edited("extractor-deployment.yaml", "containerPort: %d" % port,
                            "containerPort: %d" % (port + 1))
        self.assertTrue(any("containerPorts" in p for p in self.problems(texts)))

    def test_a_metrics_port_changed_in_one_place_is_caught(self):
        texts = self.edited("extractor-deployment.yaml", "0.0.0.0:9151", "0.0.0.0:9161")
        self.assertIn("radish-extractor: --metrics_listen port 9161 is not a containerPort",
                      self.problems(texts))

    def test_a_listen_port_changed_in_one_place_is_caught(self):
        texts = self.edited("index-statefulset.yaml", "0.0.0.0:%d" % self.idx.port,
                            "0.0.0.0:%d" % (self.idx.port + 1))
        self.assertTrue(any("--listen" in p for p in self.problems(texts)))

    def test_a_probe_on_another_port_is_caught(self):
        texts = self.edited("index-statefulset.yaml",
                            "readinessProbe:\n            grpc:\n              port: %d" %
                            self.idx.port,
                            "readinessProbe:\n            grpc:\n              port: 9000")
        self.assertTrue(any("readinessProbe" in p for p in self.problems(texts)))

    def test_the_liveness_service_is_the_servers(self):
        self.assertEqual(checks.liveness_service(SOURCE_DIR), checks.LIVENESS_SERVICE)

    def test_a_liveness_probe_on_the_readiness_service_is_caught(self):
        texts = self.edited("extractor-deployment.yaml",
                            "              service: liveness\n", "")
        self.assertTrue(any("livenessProbe asks for health service ''" in p
                            for p in self.problems(texts)))

    def test_a_service_port_changed_in_one_place_is_caught(self):
        texts = self.edited("index-service.yaml", "port: %d" % self.idx.port, "port: 50099")
        self.assertTrue(any("Service radish-index: port" in p for p in self.problems(texts)))

    def test_a_selector_that_misses_the_pods_is_caught(self):
        texts = self.edited("extractor-service.yaml",
                            "selector:\n    app.kubernetes.io/name: radish-extractor",
                            "selector:\n    app.kubernetes.io/name: radish-extractr")
        self.assertTrue(any("does not select" in p for p in self.problems(texts)))

    def test_a_service_with_a_cluster_ip_is_caught(self):
        texts = self.edited("extractor-service.yaml", "  clusterIP: None\n", "")
        self.assertTrue(any("headless" in p for p in self.problems(texts)))

    def test_an_index_deployment_or_missing_claims_is_caught(self):
        texts = self.edited("index-statefulset.yaml", "kind: StatefulSet", "kind: Deployment")
        self.assertTrue(any("StatefulSet" in p for p in self.problems(texts)))
        docs = {f: list(yaml.safe_load_all(t)) for f, t in self.texts.items()}
        broken = copy.deepcopy(docs)
        del broken["index-statefulset.yaml"][0]["spec"]["volumeClaimTemplates"]
        problems = checks.check_kubernetes(broken, self.ext, self.idx, self.drain)
        self.assertIn("radish-index: no volumeClaimTemplates", problems)

    def test_data_off_the_claimed_volume_is_caught(self):
        texts = self.edited("index-statefulset.yaml", "- --data\n            - /data",
                            "- --data\n            - /tmp/data")
        self.assertTrue(any("--data /tmp/data" in p for p in self.problems(texts)))

    def test_a_missing_or_non_cpu_autoscaler_is_caught(self):
        texts = self.edited("extractor-hpa.yaml", "name: cpu", "name: memory")
        self.assertIn("HPA has no CPU resource metric", self.problems(texts))
        texts = dict(self.texts)
        del texts["extractor-hpa.yaml"]
        problems = self.problems(texts)
        self.assertTrue(any("HorizontalPodAutoscaler" in p for p in problems))
        self.assertTrue(any("kustomization" in p for p in problems))

    def test_a_grace_period_within_the_drain_is_caught(self):
        texts = self.edited("index-statefulset.yaml", "terminationGracePeriodSeconds: ",
                            "terminationGracePeriodSeconds: 1 #")
        self.assertTrue(any("terminationGracePeriodSeconds" in p for p in self.problems(texts)))


class DockerImageTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        (cls.ext_bin, cls.ext), (cls.idx_bin, cls.idx), _ = Services.get()
        cls.dockerfile = read(DEPLOY_DIR, "docker", "Dockerfile")
        cls.binaries = (cls.ext.name, cls.idx.name, "radish")

    def test_dockerfile_is_multi_stage_debian_12_built_by_setup(self):
        self.assertEqual(checks.check_dockerfile(self.dockerfile, self.binaries), [])

    def test_a_single_stage_or_other_base_is_caught(self):
        single = self.dockerfile.split("\nFROM debian:bookworm-slim")[0]
        self.assertIn("must be multi-stage", checks.check_dockerfile(single, self.binaries)[0])
        ubuntu = self.dockerfile.replace("FROM debian:bookworm AS", "FROM ubuntu:22.04 AS")
        self.assertTrue(any("ubuntu" in p for p in checks.check_dockerfile(ubuntu, self.binaries)))

    def test_a_build_without_setup_or_a_root_runtime_is_caught(self):
        no_setup = self.dockerfile.replace("RUN bash deploy/setup.sh", "RUN true")
        self.assertTrue(any("setup.sh" in p
                            for p in checks.check_dockerfile(no_setup, self.binaries)))
        root = self.dockerfile.replace("USER 10001:10001", "USER root")
        self.assertTrue(any("root" in p for p in checks.check_dockerfile(root, self.binaries)))

    def test_dockerignore_excludes_build_dirs(self):
        text = read(SOURCE_DIR, ".dockerignore")
        self.assertEqual(checks.check_dockerignore(text, ["build", "build-deploy", ".git"]), [])
        self.assertEqual(checks.check_dockerignore("build\n", ["build-x"]),
                         ["build-x is not excluded by .dockerignore"])

    def setup_list(self, *args):
        out = subprocess.run(["bash", os.path.join(DEPLOY_DIR, "setup.sh"), "--list"] +
                             list(args), capture_output=True, text=True, timeout=30, check=True)
        return out.stdout.split()

    def test_setup_lists_the_test_packages(self):
        self.assertIn("python3-yaml", self.setup_list())
        self.assertIn("systemd", self.setup_list())

    def test_runtime_packages_cover_every_library_the_binaries_load(self):
        if not shutil.which("ldd") or not shutil.which("dpkg"):
            self.skipTest("no ldd or dpkg: not a Debian machine")
        libs = set()
        for binary in (self.ext_bin, self.idx_bin):
            out = subprocess.run(["ldd", binary], capture_output=True, text=True, check=True)
            libs.update(re.findall(r"=> (/\S+)", out.stdout))
        if any("libasan" in lib or "libtsan" in lib for lib in libs):
            self.skipTest("sanitizer build: its runtime libraries are not the image's")
        needed = owning_packages(sorted(libs))
        self.assertGreater(len(needed), 5)
        runtime = self.setup_list("--runtime")
        self.assertEqual(checks.check_runtime_packages(needed, runtime), [])
        for pkg in DLOPENED_PACKAGES:
            self.assertIn(pkg, runtime)
        grpc = next(lib for lib in needed if "libgrpc++" in lib)
        without_grpc = [p for p in runtime if p != needed[grpc]]
        self.assertTrue(any(grpc in p
                            for p in checks.check_runtime_packages(needed, without_grpc)))


def owning_packages(libs):
    """{library: the Debian package that holds it}, in one dpkg call (it is slow)."""
    candidates = {}
    for lib in libs:
        real = os.path.realpath(lib)
        # Merged /usr: dpkg may know the file under /lib or /usr/lib.
        candidates[lib] = {real, lib, re.sub(r"^/usr/", "/", real), "/usr" + real}
    paths = sorted(set().union(*candidates.values()))
    out = subprocess.run(["dpkg", "-S"] + paths, capture_output=True, text=True)
    owner = {}
    for line in out.stdout.splitlines():
        pkg, _, path = line.partition(": ")
        # "pkg:arch: path", or "pkg1, pkg2: path" for a shared directory.
        owner[path.strip()] = pkg.split(",")[0].split(":")[0]
    return {lib: next((owner[p] for p in sorted(c) if p in owner),
                      "(no package owns %s)" % lib) for lib, c in candidates.items()}


if __name__ == "__main__":
    unittest.main()
