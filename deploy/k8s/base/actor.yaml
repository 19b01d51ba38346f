# The actors: a Deployment, its replicas the scale knob (`kubectl scale deployment/mimic-actor
# --replicas=N`). No actor id is given: each pod's Hello asks the learner for a free one, so the
# replicas never clash and each plays its own trials. The only port an actor opens is its metrics
# port, which the liveness probe asks; an actor exits (and is restarted) when the learner refuses
# it, when its socket breaks, or after --connect-timeout without a learner (exit 3), and it warns
# meanwhile (event=no_learner in its log).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: mimic-actor
  labels:
    app.kubernetes.io/name: mimic
    app.kubernetes.io/component: actor
spec:
  replicas: 4
  selector:
    matchLabels:
      app.kubernetes.io/name: mimic
      app.kubernetes.io/component: actor
  template:
    metadata:
      # Prometheus's kubernetes_sd convention; docs/DEPLOY.md "Metrics" says what is served.
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9102"
        prometheus.io/path: /metrics
      labels:
        app.kubernetes.io/name: mimic
        app.kubernetes.io/component: actor
    spec:
      # SIGTERM: the actor hands on its partial batch, delivers its queue for up to 2 s, says Bye.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        # The Secret's files are root:10001, mode 0440: readable through the group.
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: actor
          image: mimic:0.1.0
          command: ["mimic-actor", "--config", "/etc/mimic/actor.toml"]
          ports:
            - name: metrics
              containerPort: 9102
          # The metrics port (--metrics in the config) is the only one this daemon opens: it
          # answers while the process lives, whatever the learner is doing.
          livenessProbe:
            httpGet:
              path: /metrics
              port: metrics
            periodSeconds: 20
            failureThreshold: 3
          resources:
            # One simulator and teacher per actor: one core at most.
            requests:
              cpu: 500m
              memory: 128Mi
            limits:
              cpu: "1"
              memory: 512Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: config
              mountPath: /etc/mimic
              readOnly: true
            - name: curve
              mountPath: /etc/mimic-curve
              readOnly: true
      volumes:
        - name: config
          configMap:
            name: mimic-config
        - name: curve
          secret:
            secretName: mimic-curve
            defaultMode: 0440
            items:
              - key: actor.key
                path: actor.key
              - key: learner.pub
                path: learner.pub
