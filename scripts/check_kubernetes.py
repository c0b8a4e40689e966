#!/usr/bin/env python3
"""Offline schema check of deploy/kubernetes manifests (kubectl's own validation needs a cluster).

Checks what a wrong manifest would break on apply or at the first rollout: the kinds and API
versions, the required fields and their types, selectors that match the pod labels, Service target
ports that name container ports, probes that run the image's health command, volumes that are
mounted, the HPA and PDB pointing at the Deployment, and a termination grace period above the
server's drain timeout (read from the server configuration given as the second argument).

  check_kubernetes.py deploy/kubernetes/tseasl.yaml deploy/config/default.yaml
"""
import sys

import yaml

KNOWN = {
    ("apps/v1", "Deployment"),
    ("v1", "Service"),
    ("policy/v1", "PodDisruptionBudget"),
    ("autoscaling/v2", "HorizontalPodAutoscaler"),
}
errors = []


def need(obj, path, kind=None):
    """The value at a dotted path, or None with an error naming it."""
    node = obj
    for key in path.split("."):
        if not isinstance(node, dict) or key not in node:
            errors.append(f"{obj.get('kind', '?')}/{obj.get('metadata', {}).get('name', '?')}: missing {path}")
            return None
        node = node[key]
    if kind is not None and not isinstance(node, kind):
        errors.append(f"{obj['kind']}/{obj['metadata']['name']}: {path} must be a {kind.__name__}")
        return None
    return node


def main():
    manifests, config_file = sys.argv[1], sys.argv[2]
    with open(manifests) as f:
        docs = [d for d in yaml.safe_load_all(f) if d is not None]
    with open(config_file) as f:
        drain_timeout = float(yaml.safe_load(f).get("server", {}).get("drain_timeout_s", 5.0))
    by_kind = {}
    for d in docs:
        key = (d.get("apiVersion"), d.get("kind"))
        if key not in KNOWN:
            errors.append(f"unexpected apiVersion/kind {key}")
            continue
        need(d, "metadata.name", str)
        by_kind.setdefault(d["kind"], []).append(d)
    deployments = by_kind.get("Deployment", [])
    if len(deployments) != 1:
        errors.append("expected one Deployment")
        return
    dep = deployments[0]
    name = dep["metadata"]["name"]
    labels = need(dep, "spec.template.metadata.labels", dict) or {}
    selector = need(dep, "spec.selector.matchLabels", dict) or {}
    if any(labels.get(k) != v for k, v in selector.items()):
        errors.append("Deployment: spec.selector.matchLabels does not match the pod template's labels")
    pod = need(dep, "spec.template.spec", dict) or {}
    grace = pod.get("terminationGracePeriodSeconds", 30)
    if not grace > drain_timeout:
        errors.append(f"Deployment: terminationGracePeriodSeconds {grace} must exceed drain_timeout_s {drain_timeout}")
    containers = need(dep, "spec.template.spec.containers", list) or []
    ports = set()
    volumes = {v["name"] for v in pod.get("volumes", [])}
    for c in containers:
        for field in ("name", "image"):
            if not isinstance(c.get(field), str):
                errors.append(f"container: {field} must be a string")
        for p in c.get("ports", []):
            if not isinstance(p.get("containerPort"), int):
                errors.append(f"container {c.get('name')}: containerPort must be an integer")
            ports.add(p.get("name"))
        for probe in ("readinessProbe", "livenessProbe"):
            cmd = c.get(probe, {}).get("exec", {}).get("command")
            grpc = c.get(probe, {}).get("grpc")
            if not (grpc or (cmd and "health" in cmd)):
                errors.append(f"container {c.get('name')}: {probe} must be a gRPC health check")
        for m in c.get("volumeMounts", []):
            if m.get("name") not in volumes:
                errors.append(f"container {c.get('name')}: volumeMount {m.get('name')} has no volume")
        args = " ".join(c.get("args", []))
        if "--config=" not in args:
            errors.append(f"container {c.get('name')}: no --config")
    for svc in by_kind.get("Service", []):
        sel = need(svc, "spec.selector", dict) or {}
        if any(labels.get(k) != v for k, v in sel.items()):
            errors.append(f"Service/{svc['metadata']['name']}: selector matches no pod of the Deployment")
        for p in need(svc, "spec.ports", list) or []:
            target = p.get("targetPort")
            if isinstance(target, str) and target not in ports:
                errors.append(f"Service/{svc['metadata']['name']}: targetPort {target} names no container port")
    for pdb in by_kind.get("PodDisruptionBudget", []):
        sel = need(pdb, "spec.selector.matchLabels", dict) or {}
        if any(labels.get(k) != v for k, v in sel.items()):
            errors.append("PodDisruptionBudget: selector matches no pod of the Deployment")
        if ("minAvailable" in pdb["spec"]) == ("maxUnavailable" in pdb["spec"]):
            errors.append("PodDisruptionBudget: exactly one of minAvailable, maxUnavailable")
    for hpa in by_kind.get("HorizontalPodAutoscaler", []):
        ref = need(hpa, "spec.scaleTargetRef", dict) or {}
        if ref.get("kind") != "Deployment" or ref.get("name") != name:
            errors.append("HorizontalPodAutoscaler: scaleTargetRef is not the Deployment")
        lo, hi = hpa["spec"].get("minReplicas", 1), need(hpa, "spec.maxReplicas", int) or 0
        if not 1 <= lo <= hi:
            errors.append("HorizontalPodAutoscaler: needs 1 <= minReplicas <= maxReplicas")


main()
for e in errors:
    print(f"{sys.argv[1]}: {e}", file=sys.stderr)
sys.exit(1 if errors else 0)
