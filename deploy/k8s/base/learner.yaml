# The learner: one pod (a StatefulSet of 1, so its state volume follows it), its state folder on
# a PersistentVolumeClaim, and the Service actors and evaluators connect to. One learner per
# dataset: never scale it above 1 (two learners over one state folder would corrupt it).
apiVersion: v1
kind: Service
metadata:
  name: mimic-learner
  labels:
    app.kubernetes.io/name: mimic
    app.kubernetes.io/component: learner
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: mimic
    app.kubernetes.io/component: learner
  ports:
    - name: ingest
      port: 5555
      targetPort: ingest
    - name: snapshots
      port: 5556
      targetPort: snapshots
    - name: reports
      port: 5557
      targetPort: reports
---
# The StatefulSet's governing Service (headless: a DNS name per pod, no virtual IP).
apiVersion: v1
kind: Service
metadata:
  name: mimic-learner-pods
  labels:
    app.kubernetes.io/name: mimic
    app.kubernetes.io/component: learner
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: mimic
    app.kubernetes.io/component: learner
  ports:
    - name: ingest
      port: 5555
      targetPort: ingest
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: mimic-learner
  labels:
    app.kubernetes.io/name: mimic
    app.kubernetes.io/component: learner
spec:
  replicas: 1
  serviceName: mimic-learner-pods
  selector:
    matchLabels:
      app.kubernetes.io/name: mimic
      app.kubernetes.io/component: learner
  template:
    metadata:
      # Prometheus's kubernetes_sd convention; docs/DEPLOY.md "Metrics" says what is served.
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9101"
        prometheus.io/path: /metrics
      labels:
        app.kubernetes.io/name: mimic
        app.kubernetes.io/component: learner
    spec:
      # SIGTERM: the learner commits what it drained, finishes its minibatches and writes a
      # checkpoint before it exits 0; give it the time.
      terminationGracePeriodSeconds: 300
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: learner
          image: mimic:0.1.0
          command: ["mimic-learner", "--config", "/etc/mimic/learner.toml"]
          ports:
            - name: ingest
              containerPort: 5555
            - name: snapshots
              containerPort: 5556
            - name: reports
              containerPort: 5557
            - name: metrics
              containerPort: 9101
          # The learner binds its ports after reading the dataset log, which takes a while for
          # a large one: the startup probe allows 10 minutes before liveness counts.
          startupProbe:
            tcpSocket:
              port: ingest
            periodSeconds: 10
            failureThreshold: 60
          readinessProbe:
            tcpSocket:
              port: ingest
            periodSeconds: 10
          livenessProbe:
            tcpSocket:
              port: ingest
            periodSeconds: 20
            failureThreshold: 3
          resources:
            # threads = 2 in learner.toml; memory-budget there stays below the limit.
            requests:
              cpu: "2"
              memory: 4Gi
            limits:
              cpu: "2"
              memory: 4Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: state
              mountPath: /var/lib/mimic/learner
            - name: config
              mountPath: /etc/mimic
              readOnly: true
            - name: curve
              mountPath: /etc/mimic-curve
              readOnly: true
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: config
          configMap:
            name: mimic-config
        - name: curve
          secret:
            secretName: mimic-curve
            defaultMode: 0440
            items:
              - key: learner.key
                path: learner.key
              - key: actor.pub
                path: actors/actor.pub
              - key: evaluator.pub
                path: evaluators/evaluator.pub
        - name: tmp
          emptyDir: {}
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
            storage: 20Gi
