# Eight actors (the base has four); `kubectl scale -n mimic deployment/mimic-actor --replicas=N`
# changes it on a running cluster until the next apply.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: mimic-actor
spec:
  replicas: 8
