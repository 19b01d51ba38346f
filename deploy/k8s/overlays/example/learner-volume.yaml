# A bigger state volume for a longer collection (about 265 bytes a tuple on the empty goal, in
# the dataset log). Choose it before the first apply: Kubernetes refuses to change the
# volumeClaimTemplates of an existing StatefulSet.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: mimic-learner
spec:
  volumeClaimTemplates:
    - metadata:
        name: state
        labels:
          app.kubernetes.io/name: mimic
          app.kubernetes.io/component: learner
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests:
            storage: 100Gi
