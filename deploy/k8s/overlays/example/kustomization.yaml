# An example overlay: the base in its own namespace, the image from a registry, eight actors and
# a bigger state volume. `kubectl apply -k deploy/k8s/overlays/example` (docs/DEPLOY.md).
# Keep the names of the base (no namePrefix or nameSuffix): the daemons' configs reach the
# learner by its Service's name, mimic-learner.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization

namespace: mimic

# `bases` and `patchesStrategicMerge`: what kustomize 2.0.3 (Debian 12's kubectl) reads; later
# versions read them too, with a deprecation warning.
bases:
  - ../../base

resources:
  - namespace.yaml

images:
  - name: mimic
    newName: registry.example.org/mimic
    newTag: 0.1.0

patchesStrategicMerge:
  - actors.yaml
  - learner-volume.yaml
