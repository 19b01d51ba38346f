#!/usr/bin/env python3
"""Checks the objects `kubectl kustomize deploy/k8s/...` rendered against what the daemons need.

Usage: check_k8s.py RENDERED.yaml LEARNER_HELP.txt VERSION [--namespace NS] [--actors N]

RENDERED.yaml is kustomize's output, LEARNER_HELP.txt what `mimic-learner --help` printed (the
learner's default ports come from there, so they are written down once, in the learner), VERSION
the project's version (the image's tag). Each daemon's options are what its container's command
line says, else its --config file, which must be a key of a ConfigMap mounted where --config
points. Prints one line per problem and exits 1 when there is any; 0 and "k8s ok" otherwise.
"""

import posixpath
import re
import sys

try:
    import tomllib
except ImportError:  # Python < 3.11
    sys.exit("check_k8s: needs Python 3.11 or later (tomllib)")
import yaml

problems = []


def bad(msg):
    problems.append(msg)


def parse_args(argv):
    if len(argv) < 4:
        sys.exit(__doc__)
    opts = {"rendered": argv[1], "help": argv[2], "version": argv[3], "namespace": None,
            "actors": None}
    rest = argv[4:]
    while rest:
        flag = rest.pop(0)
        if flag == "--namespace" and rest:
            opts["namespace"] = rest.pop(0)
        elif flag == "--actors" and rest:
            opts["actors"] = int(rest.pop(0))
        else:
            sys.exit(f"check_k8s: unknown argument {flag!r}")
    return opts


def default_ports(help_text):
    """{'ingest': 5555, ...} from the learner's --help: `--ingest TEXT=tcp://127.0.0.1:5555`."""
    ports = {}
    for flag in ("ingest", "publish", "reports"):
        m = re.search(r"--" + flag + r" TEXT=tcp://[^:\s]+:(\d+)", help_text)
        if not m:
            sys.exit(f"check_k8s: no default for --{flag} in mimic-learner --help:\n{help_text}")
        ports[flag] = int(m.group(1))
    return ports


def size_bytes(text):
    """'3GiB', '4Gi', '512Mi', '500MB', '1000' -> bytes."""
    m = re.fullmatch(r"\s*(\d+(?:\.\d+)?)\s*([KMGTkmgt]?)(i?)([Bb]?)\s*", str(text))
    if not m:
        raise ValueError(f"size {text!r}")
    number, unit, binary, _ = m.groups()
    power = " KMGT".index(unit.upper()) if unit else 0
    return int(float(number) * (1024 if binary else 1000) ** power)


def cpu_cores(text):
    text = str(text)
    return int(text[:-1]) / 1000 if text.endswith("m") else float(text)


def endpoint(text):
    """'tcp://host:port' -> (host, port)."""
    m = re.fullmatch(r"tcp://(.+):(\d+)", text or "")
    return (m.group(1), int(m.group(2))) if m else (None, None)


class Workload:
    """A StatefulSet or Deployment with one container: its volumes, mounts and options."""

    def __init__(self, obj, objects):
        self.obj = obj
        self.name = obj["metadata"]["name"]
        spec = obj["spec"]["template"]["spec"]
        self.pod = spec
        containers = spec.get("containers", [])
        if len(containers) != 1:
            bad(f"{self.name}: {len(containers)} containers, expected one")
        self.container = containers[0] if containers else {}
        self.volumes = {v["name"]: v for v in spec.get("volumes", [])}
        self.claims = {c["metadata"]["name"]: c
                       for c in obj["spec"].get("volumeClaimTemplates", [])}
        self.mounts = self.container.get("volumeMounts", [])
        self.objects = objects
        self.argv = list(self.container.get("command", [])) + list(self.container.get("args", []))
        self.config = {}
        self.config_path = self.flag("config")
        if self.config_path is None:
            bad(f"{self.name}: the command {self.argv} has no --config")
        else:
            text = self.file_text(self.config_path)
            if text is not None:
                try:
                    self.config = tomllib.loads(text)
                except tomllib.TOMLDecodeError as e:
                    bad(f"{self.name}: {self.config_path} is no TOML: {e}")

    def flag(self, name):
        """The value of --name on the command line (--name V or --name=V), else None."""
        for i, a in enumerate(self.argv):
            if a == "--" + name and i + 1 < len(self.argv):
                return self.argv[i + 1]
            if a.startswith("--" + name + "="):
                return a.split("=", 1)[1]
        return None

    def option(self, name):
        value = self.flag(name)
        return value if value is not None else self.config.get(name)

    def mount_of(self, path):
        """(mount, path inside the volume) of the deepest volumeMount holding path, else None."""
        best = None
        for m in self.mounts:
            mp = m["mountPath"].rstrip("/")
            if path == mp or path.startswith(mp + "/"):
                if best is None or len(mp) > len(best[0]["mountPath"].rstrip("/")):
                    best = (m, posixpath.relpath(path, mp) if path != mp else "")
        return best

    def projected_files(self, volume):
        """{path in the volume: (kind, object name, key)} of a configMap or secret volume."""
        for kind, ref in (("ConfigMap", "configMap"), ("Secret", "secret")):
            source = volume.get(ref)
            if source is None:
                continue
            name = source.get("name") if ref == "configMap" else source.get("secretName")
            obj = self.objects.get((kind, name))
            if obj is None:
                bad(f"{self.name}: volume {volume['name']} names the {kind} {name}, which is not "
                    "rendered")
                return {}
            keys = list(obj.get("data", {}) or {}) + list(obj.get("stringData", {}) or {})
            items = source.get("items")
            if items:
                return {i["path"]: (kind, name, i["key"]) for i in items}
            return {k: (kind, name, k) for k in keys}
        return None

    def file_text(self, path):
        """The text of the ConfigMap key mounted at path, or None (a problem is recorded)."""
        found = self.mount_of(path)
        if found is None:
            bad(f"{self.name}: nothing is mounted where {path} is")
            return None
        mount, rel = found
        volume = self.volumes.get(mount["name"])
        files = self.projected_files(volume) if volume else None
        if not files or rel not in files or files[rel][0] != "ConfigMap":
            bad(f"{self.name}: {path} is not a ConfigMap key in volume {mount['name']}")
            return None
        _, name, key = files[rel]
        data = self.objects[("ConfigMap", name)].get("data", {})
        if key not in data:
            bad(f"{self.name}: the ConfigMap {name} has no key {key} (for {path})")
            return None
        return data[key]

    def secret_key(self, path, what):
        """The Secret key mounted at path (a file), or None (a problem is recorded)."""
        found = self.mount_of(path)
        if found is None:
            bad(f"{self.name}: {what} {path}: no volume is mounted there")
            return None
        mount, rel = found
        volume = self.volumes.get(mount["name"], {})
        files = self.projected_files(volume)
        if files is None or "secret" not in volume:
            bad(f"{self.name}: {what} {path}: volume {mount['name']} is no Secret")
            return None
        if rel not in files:
            bad(f"{self.name}: {what} {path}: the Secret volume {mount['name']} has no {rel} "
                f"(it has {sorted(files)})")
            return None
        _, name, key = files[rel]
        if key not in (self.objects[("Secret", name)].get("data") or {}):
            bad(f"{self.name}: {what} {path}: the Secret {name} has no key {key}")
            return None
        return key

    def secret_folder(self, path, what):
        """The Secret keys of the *.pub files mounted in folder path (a problem when none)."""
        found = self.mount_of(path)
        if found is None:
            bad(f"{self.name}: {what} {path}: no volume is mounted there")
            return set()
        mount, rel = found
        volume = self.volumes.get(mount["name"], {})
        files = self.projected_files(volume) or {}
        if "secret" not in volume:
            bad(f"{self.name}: {what} {path}: volume {mount['name']} is no Secret")
            return set()
        keys = {key for p, (_, _, key) in files.items()
                if posixpath.dirname(p) == rel and p.endswith(".pub")}
        if not keys:
            bad(f"{self.name}: {what} {path}: no *.pub file is mounted in that folder")
        return keys


def main():
    opts = parse_args(sys.argv)
    with open(opts["help"]) as f:
        ports = default_ports(f.read())
    with open(opts["rendered"]) as f:
        docs = [d for d in yaml.safe_load_all(f) if d]
    objects = {(d["kind"], d["metadata"]["name"]): d for d in docs}
    kinds = {d["kind"] for d in docs}
    for kind in ("Service", "StatefulSet", "Deployment", "ConfigMap", "Secret"):
        if kind not in kinds:
            bad(f"no {kind} rendered (kinds: {sorted(kinds)})")

    def one(kind, prefix):
        found = [d for (k, n), d in objects.items() if k == kind and n.startswith(prefix)]
        if len(found) != 1:
            bad(f"{len(found)} {kind} objects named {prefix}*, expected one")
            return None
        return found[0]

    learner_obj = one("StatefulSet", "mimic-learner")
    actor_obj = one("Deployment", "mimic-actor")
    evaluator_obj = one("Deployment", "mimic-evaluator")
    service = objects.get(("Service", "mimic-learner"))
    if service is None:
        bad("no Service mimic-learner")
    if opts["namespace"]:
        for d in docs:
            if d["kind"] != "Namespace" and d["metadata"].get("namespace") != opts["namespace"]:
                bad(f"{d['kind']} {d['metadata']['name']} is not in namespace {opts['namespace']}")
    if None in (learner_obj, actor_obj, evaluator_obj, service):
        return finish()

    learner = Workload(learner_obj, objects)
    actor = Workload(actor_obj, objects)
    evaluator = Workload(evaluator_obj, objects)

    # Images: one image for every daemon, tagged with the project's version. The daemons run as
    # a user other than root, so a Secret or ConfigMap file must be readable by all or by the
    # pod's fsGroup.
    for w in (learner, actor, evaluator):
        ctx = w.pod.get("securityContext", {})
        for v in w.volumes.values():
            source = v.get("secret") or v.get("configMap")
            if source is None:
                continue
            modes = [i.get("mode", source.get("defaultMode", 0o644))
                     for i in source.get("items") or [{}]]
            for mode in sorted(set(modes)):
                if not mode & 0o004 and not (mode & 0o040 and ctx.get("fsGroup") is not None):
                    bad(f"{w.name}: volume {v['name']} has files of mode {mode:o}, which user "
                        f"{ctx.get('runAsUser')} cannot read without an fsGroup")
        image = w.container.get("image", "")
        name, _, tag = image.rpartition(":")
        if tag != opts["version"] or not (name == "mimic" or name.endswith("/mimic")):
            bad(f"{w.name}: image {image!r} is not mimic:{opts['version']}")
        res = w.container.get("resources", {})
        for side in ("requests", "limits"):
            for r in ("cpu", "memory"):
                if r not in res.get(side, {}):
                    bad(f"{w.name}: no resources.{side}.{r}")

    # The learner binds all of the pod's interfaces on its default ports.
    bound = {}
    for flag, port in ports.items():
        host, p = endpoint(learner.option(flag))
        if host not in ("0.0.0.0", "*") or p != port:
            bad(f"mimic-learner: --{flag} is {learner.option(flag)!r}, not tcp://0.0.0.0:{port} "
                "(the default port, on every interface of the pod)")
        bound[flag] = p
    container_ports = {cp.get("name"): cp["containerPort"]
                       for cp in learner.container.get("ports", [])
                       if cp.get("name") != "metrics"}
    if sorted(container_ports.values()) != sorted(ports.values()):
        bad(f"mimic-learner: containerPorts {sorted(container_ports.values())} are not the "
            f"learner's ports {sorted(ports.values())}")

    def target(port_spec):
        t = port_spec.get("targetPort", port_spec["port"])
        return container_ports.get(t) if isinstance(t, str) else t

    service_ports = {p["port"]: target(p) for p in service["spec"].get("ports", [])}
    if sorted(service_ports) != sorted(ports.values()):
        bad(f"Service mimic-learner: ports {sorted(service_ports)} are not the learner's default "
            f"ports {sorted(ports.values())}")
    for port, t in service_ports.items():
        if t != port:
            bad(f"Service mimic-learner: port {port} targets {t}, not the container's {port}")
    selector = service["spec"].get("selector", {})
    labels = learner_obj["spec"]["template"]["metadata"].get("labels", {})
    if not selector or any(labels.get(k) != v for k, v in selector.items()):
        bad(f"Service mimic-learner: selector {selector} does not select the learner's pods "
            f"({labels})")
    governing = objects.get(("Service", learner_obj["spec"].get("serviceName")))
    if governing is None or governing["spec"].get("clusterIP") != "None":
        bad(f"StatefulSet mimic-learner: serviceName {learner_obj['spec'].get('serviceName')!r} "
            "is no headless Service")

    # One learner, its --dir on the claim of the StatefulSet.
    if learner_obj["spec"].get("replicas", 1) != 1:
        bad("StatefulSet mimic-learner: replicas is not 1 (one learner per state folder)")
    state_dir = learner.option("dir")
    if not state_dir:
        bad("mimic-learner: no --dir")
    else:
        mounts = [m for m in learner.mounts if m["mountPath"].rstrip("/") == state_dir.rstrip("/")]
        if not mounts:
            bad(f"mimic-learner: nothing is mounted at its --dir {state_dir} "
                f"(mounts: {[m['mountPath'] for m in learner.mounts]})")
        elif mounts[0]["name"] not in learner.claims:
            bad(f"mimic-learner: the mount at --dir {state_dir} is volume {mounts[0]['name']}, "
                f"not one of the volumeClaimTemplates {sorted(learner.claims)}")
    for probe in ("readinessProbe", "livenessProbe"):
        p = learner.container.get(probe, {}).get("tcpSocket", {}).get("port")
        p = container_ports.get(p) if isinstance(p, str) else p
        if p != ports["ingest"]:
            bad(f"mimic-learner: {probe} is not a tcpSocket on the ingest port {ports['ingest']}")
    if learner.pod.get("terminationGracePeriodSeconds", 30) < 60:
        bad("mimic-learner: terminationGracePeriodSeconds below 60 leaves no time for the "
            "checkpoint at SIGTERM")
    # The learner sizes its dataset from the node's MemTotal unless told: the budget must fit the
    # container's limit.
    limit = learner.container.get("resources", {}).get("limits", {}).get("memory")
    budget = learner.option("memory-budget")
    capacity = learner.option("capacity")
    if limit and not capacity:
        try:
            b = size_bytes(budget) if budget is not None else 0
        except ValueError:
            b = 0
        if not 0 < b < size_bytes(limit):
            bad(f"mimic-learner: memory-budget {budget!r} must be set below the memory limit "
                f"{limit} (0 means half of the node's memory)")
    cpu_limit = learner.container.get("resources", {}).get("limits", {}).get("cpu")
    threads = learner.option("threads")
    if cpu_limit and threads and int(threads) > cpu_cores(cpu_limit):
        bad(f"mimic-learner: threads {threads} exceed the cpu limit {cpu_limit}")

    # Metrics: each daemon serves on every interface of its pod, on the port its container
    # names "metrics" and its pod's prometheus.io/port annotation gives; the actors' and the
    # evaluator's liveness probes ask that port.
    for w, obj in ((learner, learner_obj), (actor, actor_obj), (evaluator, evaluator_obj)):
        address = w.option("metrics")
        host, _, port = (address or "").rpartition(":")
        if host != "0.0.0.0" or not port.isdigit():
            bad(f"{w.name}: metrics is {address!r}, not 0.0.0.0:PORT")
            continue
        named = {cp.get("name"): cp["containerPort"] for cp in w.container.get("ports", [])}
        if named.get("metrics") != int(port):
            bad(f"{w.name}: no containerPort named metrics at {port} (ports: {named})")
        notes = obj["spec"]["template"]["metadata"].get("annotations", {})
        if notes.get("prometheus.io/scrape") != "true" or notes.get("prometheus.io/port") != port:
            bad(f"{w.name}: pod annotations {notes} do not point Prometheus at port {port}")
        if w is not learner:
            probe = w.container.get("livenessProbe", {}).get("httpGet", {})
            if probe.get("port") not in ("metrics", int(port)) or probe.get("path") != "/metrics":
                bad(f"{w.name}: the liveness probe {probe} does not ask /metrics on port {port}")

    # Actors and evaluators reach the learner by its Service's DNS name.
    service_hosts = {"mimic-learner"}
    ns = opts["namespace"]
    if ns:
        service_hosts |= {f"mimic-learner.{ns}", f"mimic-learner.{ns}.svc",
                          f"mimic-learner.{ns}.svc.cluster.local"}
    for w, flag, port in ((actor, "learner", ports["ingest"]),
                          (evaluator, "snapshots", ports["publish"]),
                          (evaluator, "reports", ports["reports"])):
        host, p = endpoint(w.option(flag))
        if host not in service_hosts or p != port:
            bad(f"{w.name}: --{flag} is {w.option(flag)!r}, not the Service "
                f"tcp://mimic-learner:{port}")
    replicas = actor_obj["spec"].get("replicas")
    if not isinstance(replicas, int) or replicas < 1:
        bad(f"Deployment mimic-actor: replicas {replicas!r}, expected a number of actors")
    elif opts["actors"] is not None and replicas != opts["actors"]:
        bad(f"Deployment mimic-actor: replicas {replicas}, expected {opts['actors']}")
    if actor.option("actor-id") is not None and (replicas or 0) > 1:
        bad("mimic-actor: every replica would say the same --actor-id; leave it out so the "
            "learner assigns one per pod")

    # CURVE: each --curve-key and --learner-key is a Secret file; the learner's allow-lists hold
    # the public halves of the clients' secret keys.
    learner_secret = learner.option("curve-key")
    if not learner_secret:
        bad("mimic-learner: no curve-key (CURVE off on ports reachable in the cluster)")
        return finish()
    lkey = learner.secret_key(learner_secret, "--curve-key")
    allowed = {"curve-actors": set(), "curve-evaluators": set()}
    for flag in allowed:
        paths = learner.option(flag) or []
        for path in [paths] if isinstance(paths, str) else paths:
            allowed[flag] |= learner.secret_folder(path, "--" + flag)
    for w, flag in ((actor, "curve-actors"), (evaluator, "curve-evaluators")):
        ck, lk = w.option("curve-key"), w.option("learner-key")
        if not ck or not lk:
            bad(f"{w.name}: curve-key and learner-key must both be set (the learner has CURVE on)")
            continue
        own = w.secret_key(ck, "--curve-key")
        peer = w.secret_key(lk, "--learner-key")
        if lkey and peer and peer != lkey.removesuffix(".key") + ".pub":
            bad(f"{w.name}: --learner-key is the Secret's {peer}, not the public half of the "
                f"learner's {lkey}")
        if own and own.removesuffix(".key") + ".pub" not in allowed[flag]:
            bad(f"{w.name}: the public half of its key {own} is not in the learner's --{flag} "
                f"({sorted(allowed[flag])})")
    return finish()


def finish():
    for p in problems:
        print("check_k8s:", p)
    if problems:
        return 1
    print("k8s ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
