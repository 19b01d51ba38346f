# mimic on Kubernetes: `kubectl apply -k deploy/k8s/base` (docs/DEPLOY.md). Before the first
# apply, write the CURVE keys this reads into keys/ (never committed, see .gitignore):
#   mimic-keygen --dir deploy/k8s/base/keys learner actor evaluator
# Written for kustomize 2.0.3 (kubectl 1.20, Debian 12's kubernetes-client) and later.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization

resources:
  - learner.yaml
  - actor.yaml
  - evaluator.yaml

# The daemons' config files, one ConfigMap mounted at /etc/mimic in every pod. The name gets a
# hash of the contents, so an edited config rolls the pods.
configMapGenerator:
  - name: mimic-config
    files:
      - config/learner.toml
      - config/actor.toml
      - config/evaluator.toml

# The CURVE key files of mimic-keygen; each pod mounts the ones it needs at /etc/mimic-curve.
# All actor pods share the actor key (the learner admits keys, not actor ids).
secretGenerator:
  - name: mimic-curve
    type: Opaque
    files:
      - keys/learner.key
      - keys/learner.pub
      - keys/actor.key
      - keys/actor.pub
      - keys/evaluator.key
      - keys/evaluator.pub
