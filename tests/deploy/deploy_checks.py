"""Consistency checks for the files under deploy/: systemd units, Kubernetes
manifests, the Dockerfile and setup.sh's runtime package list.

Every check returns a list of problems (empty when the files agree), so the
tests can assert both that the real files pass and that a file broken in one
place is caught. The services' facts (default ports, known flags) come from
the built binaries' --help, never from a copy kept here.
"""
import fnmatch
import os
import re
import shlex

# Where the services' shared start-up sets the drain after SIGTERM.
SERVER_MAIN_HEADER = os.path.join("services", "common", "server_main.h")

UNIT_SANDBOX = {
    "DynamicUser": "yes",
    "ProtectSystem": "strict",
    "ProtectHome": "yes",
    "PrivateTmp": "yes",
    "NoNewPrivileges": "yes",
    "Restart": "on-failure",
    "KillSignal": "SIGTERM",
}
SECRET_FLAGS = ("--tls_cert", "--tls_key", "--tls_client_ca", "--auth_tokens_file")
# The health service name that stays SERVING under load (kLivenessHealthService
# in services/common/server_main.h); "" turns NOT_SERVING when a server is full,
# which must not get a busy pod restarted.
LIVENESS_SERVICE = "liveness"


class ServiceFacts:
    """What one binary says about itself in --help."""

    def __init__(self, name, help_text):
        self.name = name
        self.defaults = {}  # flag name -> default, as --help prints it
        # --help prints each flag as `  --name=DEFAULT` (or `  --name` when
        # the default is empty) on a line of its own, its help indented below
        # (services/common/program_flags.h).
        for m in re.finditer(r"^  --(\w+)(?:=(.*))?$", help_text, re.M):
            self.defaults[m.group(1)] = m.group(2) or ""
        self.flags = set(self.defaults)
        listen = self.defaults.get("listen", "")
        self.port = int(listen.rsplit(":", 1)[1]) if ":" in listen else None


def liveness_service(source_dir):
    """kLivenessHealthService of services/common/server_main.h."""
    with open(os.path.join(source_dir, SERVER_MAIN_HEADER)) as f:
        m = re.search(r'kLivenessHealthService\[\] = "([^"]*)"', f.read())
    if not m:
        raise ValueError("no kLivenessHealthService in " + SERVER_MAIN_HEADER)
    return m.group(1)


def drain_seconds(source_dir):
    """The shutdown grace of services/common/server_main.h, in seconds."""
    with open(os.path.join(source_dir, SERVER_MAIN_HEADER)) as f:
        m = re.search(r"shutdown_grace\{(\d+)\}", f.read())
    if not m:
        raise ValueError("no shutdown_grace{MS} default in " + SERVER_MAIN_HEADER)
    return int(m.group(1)) / 1000.0


def parse_flags(args):
    """--name VALUE and --name=VALUE pairs of an argument list, in order."""
    flags = []
    i = 0
    while i < len(args):
        a = args[i]
        if a.startswith("--"):
            if "=" in a:
                name, value = a[2:].split("=", 1)
            elif i + 1 < len(args) and not args[i + 1].startswith("--"):
                name, value = a[2:], args[i + 1]
                i += 1
            else:
                name, value = a[2:], None
            flags.append((name, value))
        i += 1
    return flags


def check_command(where, args, facts, port_host):
    """A service command line: right binary, known flags, --listen on its port."""
    problems = []
    if not args or os.path.basename(args[0]) != facts.name:
        return ["%s: runs %r, not %s" % (where, args[:1], facts.name)]
    flags = dict(parse_flags(args[1:]))
    for name in flags:
        if name not in facts.flags:
            problems.append("%s: %s has no flag --%s" % (where, facts.name, name))
    listen = flags.get("listen")
    expected = "%s:%d" % (port_host, facts.port)
    if listen != expected:
        problems.append("%s: --listen %s, expected %s (the default port of %s)" %
                        (where, listen, expected, facts.name))
    return problems


# --- systemd ---------------------------------------------------------------

def parse_unit(text):
    """{section: [(key, value)]} of a unit file; comments and blanks dropped."""
    sections = {}
    current = None
    for line in text.splitlines():
        line = line.strip()
        if not line or line[0] in "#;":
            continue
        if line.startswith("[") and line.endswith("]"):
            current = sections.setdefault(line[1:-1], [])
        elif "=" in line and current is not None:
            key, value = line.split("=", 1)
            current.append((key.strip(), value.strip()))
    return sections


def timespan_seconds(value):
    m = re.fullmatch(r"(\d+)\s*(s|sec|min|m)?", value)
    if not m:
        return None
    return int(m.group(1)) * (60 if m.group(2) in ("min", "m") else 1)


def check_unit(text, facts, drain_s, state_directory=None):
    """A service unit: sandboxed, drains on SIGTERM, runs the installed binary."""
    problems = []
    service = parse_unit(text).get("Service")
    if service is None:
        return ["no [Service] section"]
    values = {}
    for key, value in service:
        values.setdefault(key, []).append(value)
    last = {k: v[-1] for k, v in values.items()}
    for key, want in UNIT_SANDBOX.items():
        if last.get(key) != want:
            problems.append("%s=%s, expected %s" % (key, last.get(key), want))
    stop = timespan_seconds(last.get("TimeoutStopSec", ""))
    if stop is None or stop <= drain_s:
        problems.append("TimeoutStopSec=%s must exceed the %g s drain" %
                        (last.get("TimeoutStopSec"), drain_s))
    if "LimitNOFILE" not in last:
        problems.append("no LimitNOFILE")
    if "LoadCredential" in last:
        problems.append("an active LoadCredential: the unit must start without secrets")
    for flag in SECRET_FLAGS:
        if not re.search(r"^#.*%s %%d/" % flag, text, re.M):
            problems.append("no commented-out %s %%d/... (LoadCredential) example" % flag)

    execs = [v for v in values.get("ExecStart", []) if v]
    if len(execs) != 1:
        return problems + ["%d ExecStart lines, expected 1" % len(execs)]
    args = shlex.split(execs[0])
    if args[0] != "/usr/local/bin/" + facts.name:
        problems.append("ExecStart runs %s, not /usr/local/bin/%s (cmake --install)" %
                        (args[0], facts.name))
    problems += check_command("ExecStart", args, facts, "127.0.0.1")
    if state_directory is not None:
        if last.get("StateDirectory") != state_directory:
            problems.append("StateDirectory=%s, expected %s" %
                            (last.get("StateDirectory"), state_directory))
        data = dict(parse_flags(args[1:])).get("data")
        if data != "/var/lib/" + state_directory:
            problems.append("--data %s is not the state directory /var/lib/%s" %
                            (data, state_directory))
    return problems


def check_extractor_unit(text, facts, drain_s):
    problems = check_unit(text, facts, drain_s)
    # llvmpipe JIT-compiles shaders into writable+executable pages.
    if ("MemoryDenyWriteExecute", "yes") in parse_unit(text).get("Service", []):
        problems.append("MemoryDenyWriteExecute=yes breaks EGL on llvmpipe (JIT)")
    return problems


def exec_start_for(text, binary_path):
    """The unit with its /usr/local/bin ExecStart pointing at binary_path."""
    return re.sub(r"^(ExecStart=)/usr/local/bin/\S+", r"\g<1>" + binary_path, text,
                  flags=re.M)


# --- Kubernetes ------------------------------------------------------------

def _by_kind(docs, kind):
    return [d for d in docs if d.get("kind") == kind]


def _one(docs, kind, name, problems):
    found = [d for d in _by_kind(docs, kind) if d.get("metadata", {}).get("name") == name]
    if len(found) != 1:
        problems.append("%d %s named %s, expected 1" % (len(found), kind, name))
        return None
    return found[0]


def _selects(selector, labels):
    return bool(selector) and all(labels.get(k) == v for k, v in selector.items())


def _container(workload, name, problems):
    containers = workload["spec"]["template"]["spec"].get("containers", [])
    found = [c for c in containers if c.get("name") == name]
    if len(found) != 1:
        problems.append("%s: no container %s" % (workload["metadata"]["name"], name))
        return None
    return found[0]


def _check_workload(workload, service, facts, drain_s, problems):
    """Labels, selectors, ports and probes of one service's pods."""
    name = facts.name
    spec = workload["spec"]
    labels = spec["template"].get("metadata", {}).get("labels", {})
    if not _selects(spec.get("selector", {}).get("matchLabels"), labels):
        problems.append("%s: selector does not match its pod labels" % name)
    grace = spec["template"]["spec"].get("terminationGracePeriodSeconds", 30)
    if grace <= drain_s:
        problems.append("%s: terminationGracePeriodSeconds %s must exceed the %g s drain" %
                        (name, grace, drain_s))
    c = _container(workload, name, problems)
    if c is None:
        return None
    problems += check_command(name + " command", c.get("command", []) + c.get("args", []),
                              facts, "0.0.0.0")
    ports = {p.get("name"): p.get("containerPort") for p in c.get("ports", [])}
    if facts.port not in ports.values():
        problems.append("%s: containerPorts %s lack the default %d" %
                        (name, sorted(ports.values()), facts.port))
    # Every other listener (e.g. --metrics_listen) needs its port declared too.
    for flag, value in parse_flags(c.get("command", []) + c.get("args", [])):
        if flag.endswith("listen") and value and ":" in value:
            port = int(value.rsplit(":", 1)[1])
            if port not in ports.values():
                problems.append("%s: --%s port %d is not a containerPort" % (name, flag, port))
    for probe in ("readinessProbe", "livenessProbe", "startupProbe"):
        if probe not in c:
            if probe != "startupProbe":
                problems.append("%s: no %s" % (name, probe))
            continue
        grpc = c[probe].get("grpc")
        if not grpc or grpc.get("port") != facts.port:
            problems.append("%s: %s is not a grpc probe on port %d" %
                            (name, probe, facts.port))
            continue
        want = "" if probe == "readinessProbe" else LIVENESS_SERVICE
        if grpc.get("service", "") != want:
            problems.append("%s: %s asks for health service %r, expected %r" %
                            (name, probe, grpc.get("service", ""), want))
    resources = c.get("resources", {})
    for part in ("requests", "limits"):
        for what in ("cpu", "memory"):
            if what not in resources.get(part, {}):
                problems.append("%s: no resources.%s.%s" % (name, part, what))
    if service is not None:
        if not _selects(service["spec"].get("selector"), labels):
            problems.append("Service %s does not select the %s pods" %
                            (service["metadata"]["name"], name))
        for sp in service["spec"].get("ports", []):
            target = sp.get("targetPort", sp.get("port"))
            target = ports.get(target) if isinstance(target, str) else target
            if sp.get("port") != facts.port or target != facts.port:
                problems.append("Service %s: port %s -> %s (%s), expected %d -> %d" %
                                (service["metadata"]["name"], sp.get("port"),
                                 sp.get("targetPort"), target, facts.port, facts.port))
    return c


def check_kubernetes(files, extractor, index, drain_s):
    """files: {file name: [parsed YAML documents]} of deploy/k8s."""
    problems = []
    docs = []
    for fname, fdocs in sorted(files.items()):
        for d in fdocs:
            if not isinstance(d, dict) or not d.get("apiVersion") or not d.get("kind"):
                problems.append("%s: a document without apiVersion and kind" % fname)
            elif d["kind"] != "Kustomization":
                docs.append(d)
    kustomization = [d for f in files.values() for d in f
                     if isinstance(d, dict) and d.get("kind") == "Kustomization"]
    if len(kustomization) != 1:
        problems.append("%d Kustomization documents, expected 1" % len(kustomization))
    else:
        listed = set(kustomization[0].get("resources", []))
        manifests = {f for f in files if f != "kustomization.yaml"}
        if listed != manifests:
            problems.append("kustomization resources %s != manifests %s" %
                            (sorted(listed), sorted(manifests)))

    deployment = _one(docs, "Deployment", extractor.name, problems)
    ext_service = _one(docs, "Service", extractor.name, problems)
    hpa = _one(docs, "HorizontalPodAutoscaler", extractor.name, problems)
    statefulset = _one(docs, "StatefulSet", index.name, problems)
    idx_service = _one(docs, "Service", index.name, problems)
    if _by_kind(docs, "Deployment") and statefulset is None:
        problems.append("the index must be a StatefulSet (its data volume)")

    if deployment is not None:
        _check_workload(deployment, ext_service, extractor, drain_s, problems)
    if ext_service is not None and ext_service["spec"].get("clusterIP") != "None":
        problems.append("Service %s must be headless (clusterIP: None) so clients "
                        "balance per call" % extractor.name)
    if hpa is not None:
        target = hpa["spec"].get("scaleTargetRef", {})
        if target.get("kind") != "Deployment" or target.get("name") != extractor.name:
            problems.append("HPA scales %s/%s, not Deployment/%s" %
                            (target.get("kind"), target.get("name"), extractor.name))
        cpu = [m for m in hpa["spec"].get("metrics", [])
               if m.get("type") == "Resource" and m.get("resource", {}).get("name") == "cpu"]
        if not cpu:
            problems.append("HPA has no CPU resource metric")

    if statefulset is not None:
        c = _check_workload(statefulset, idx_service, index, drain_s, problems)
        spec = statefulset["spec"]
        if spec.get("replicas", 1) != 1:
            problems.append("radish-index: %s replicas; one server owns a data directory" %
                            spec.get("replicas"))
        if idx_service is not None and spec.get("serviceName") != index.name:
            problems.append("StatefulSet serviceName %s is not Service %s" %
                            (spec.get("serviceName"), index.name))
        claims = {t.get("metadata", {}).get("name") for t in spec.get("volumeClaimTemplates", [])}
        if not claims:
            problems.append("radish-index: no volumeClaimTemplates")
        if c is not None:
            data = dict(parse_flags((c.get("command", []) + c.get("args", []))[1:])).get("data")
            mounts = [m for m in c.get("volumeMounts", []) if m.get("name") in claims]
            on_claim = data is not None and any(
                data == m["mountPath"] or data.startswith(m["mountPath"].rstrip("/") + "/")
                for m in mounts)
            if not on_claim:
                problems.append("radish-index: --data %s is not on a volumeClaimTemplate's "
                                "mount %s" % (data, [m.get("mountPath") for m in mounts]))
    return problems


# --- Docker ----------------------------------------------------------------

def dockerfile_instructions(text):
    """[(INSTRUCTION, arguments)] with continuation lines joined."""
    joined = re.sub(r"\\\n", " ", text)
    out = []
    for line in joined.splitlines():
        line = line.strip()
        if line and not line.startswith("#"):
            word, _, rest = line.partition(" ")
            out.append((word.upper(), rest.strip()))
    return out


def check_dockerfile(text, binaries):
    """Multi-stage on Debian 12, built by setup.sh, runtime as non-root."""
    problems = []
    stages = []  # [(name, base, [(instruction, args)])]
    for word, rest in dockerfile_instructions(text):
        if word == "FROM":
            m = re.fullmatch(r"(\S+)(?:\s+AS\s+(\S+))?", rest, re.I)
            stages.append((m.group(2) if m else None, m.group(1) if m else rest, []))
        elif stages:
            stages[-1][2].append((word, rest))
    if len(stages) < 2:
        return ["%d stage(s): the Dockerfile must be multi-stage" % len(stages)]
    debian12 = re.compile(r"debian:(bookworm|12)(\b|-|$)")
    for name, base, _ in stages:
        if not debian12.match(base):
            problems.append("stage %s is based on %s, not debian:bookworm / debian:12" %
                            (name, base))
    build_name, _, build = stages[0]
    _, runtime_base, runtime = stages[-1]
    runs = " ; ".join(a for w, a in build if w == "RUN")
    if not re.search(r"bash deploy/setup\.sh(\s|&|;|$)", runs):
        problems.append("the build stage does not run `bash deploy/setup.sh`")
    if "cmake --install" not in runs:
        problems.append("the build stage does not `cmake --install`")
    if "slim" not in runtime_base:
        problems.append("the runtime stage %s is not a -slim image" % runtime_base)
    if not any(w == "RUN" and "setup.sh --runtime" in a for w, a in runtime):
        problems.append("the runtime stage does not run `setup.sh --runtime`")
    users = [a for w, a in runtime if w == "USER"]
    if not users or users[-1].split(":")[0] in ("root", "0"):
        problems.append("the runtime stage runs as root (no USER, or USER root)")
    copied = " ".join(a for w, a in runtime if w == "COPY" and
                      a.startswith("--from=%s " % build_name))
    for b in binaries:
        if "/usr/local/bin/" + b not in copied:
            problems.append("the runtime stage does not copy /usr/local/bin/%s from %s" %
                            (b, build_name))
    return problems


def check_dockerignore(text, build_dirs):
    """Each of build_dirs (e.g. build, build-deploy) is excluded."""
    patterns = [p.strip().rstrip("/") for p in text.splitlines()
                if p.strip() and not p.startswith("#")]
    return ["%s is not excluded by .dockerignore" % d for d in build_dirs
            if not any(fnmatch.fnmatch(d, p) for p in patterns)]


def check_runtime_packages(needed, runtime_packages):
    """needed: {library path: owning package}; every owner must be listed."""
    listed = set(runtime_packages)
    return ["%s (package %s) is not in setup.sh --runtime" % (lib, pkg)
            for lib, pkg in sorted(needed.items()) if pkg not in listed]
