# The evaluator: plays every snapshot the learner publishes and pushes its report back (the
# learner keeps them in reports.jsonl). One replica is enough: evaluators with the same trials and
# seed score a snapshot alike. Its one port is its metrics port, which the liveness probe asks;
# it exits (and is restarted) when a socket breaks, and logs event=waiting_for_snapshot while
# none comes.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: mimic-evaluator
  labels:
    app.kubernetes.io/name: mimic
    app.kubernetes.io/component: evaluator
spec:
  replicas: 1
  # The old pod goes before the new one starts: never two evaluators reporting the same snapshots.
  strategy:
    type: Recreate
  selector:
    matchLabels:
      app.kubernetes.io/name: mimic
      app.kubernetes.io/component: evaluator
  template:
    metadata:
      # Prometheus's kubernetes_sd convention; docs/DEPLOY.md "Metrics" says what is served.
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9103"
        prometheus.io/path: /metrics
      labels:
        app.kubernetes.io/name: mimic
        app.kubernetes.io/component: evaluator
    spec:
      terminationGracePeriodSeconds: 60
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: evaluator
          image: mimic:0.1.0
          command: ["mimic-evaluator", "--config", "/etc/mimic/evaluator.toml"]
          ports:
            - name: metrics
              containerPort: 9103
          # The metrics port (--metrics in the config) is the only one this daemon opens: it
          # answers while the process lives, whatever the learner is doing.
          livenessProbe:
            httpGet:
              path: /metrics
              port: metrics
            periodSeconds: 20
            failureThreshold: 3
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              cpu: "1"
              memory: 1Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: out
              mountPath: /var/lib/mimic/evaluator
            - name: config
              mountPath: /etc/mimic
              readOnly: true
            - name: curve
              mountPath: /etc/mimic-curve
              readOnly: true
      volumes:
        - name: out
          emptyDir: {}
        - name: config
          configMap:
            name: mimic-config
        - name: curve
          secret:
            secretName: mimic-curve
            defaultMode: 0440
            items:
              - key: evaluator.key
                path: evaluator.key
              - key: learner.pub
                path: learner.pub
