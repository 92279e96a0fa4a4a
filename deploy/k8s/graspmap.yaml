# graspmap on Kubernetes: several replicas behind one Service, sharing their
# job sweeps through one PostgreSQL database (see deploy/README.md).
#
#   kubectl create secret generic graspmap-db \
#     --from-literal=url='postgres://graspmap:CHANGE-ME@postgres:5432/graspmap'
#   kubectl create secret generic graspmap-api-keys --from-literal=keys='KEY1,KEY2'  # optional
#   kubectl apply -f deploy/k8s/graspmap.yaml
#
# The image is the repository's Dockerfile (`docker build -t graspmap:0.1.0 .`),
# pushed wherever the cluster pulls from.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: graspmap
  labels:
    app.kubernetes.io/name: graspmap
spec:
  replicas: 3
  selector:
    matchLabels:
      app.kubernetes.io/name: graspmap
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: graspmap
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "8080"
        prometheus.io/path: /metrics
    spec:
      # Longer than the request timeout (GRASPMAP_REQUEST_TIMEOUT): SIGTERM
      # stops intake, answers the requests in flight and returns the running
      # chunks' leases, so other replicas pick them up at once.
      terminationGracePeriodSeconds: 45
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: graspmap
          image: graspmap:0.1.0
          args: ["serve"]
          ports:
            - name: http
              containerPort: 8080
          env:
            - name: GRASPMAP_ADDR
              value: "0.0.0.0:8080"
            - name: GRASPMAP_DB
              valueFrom:
                secretKeyRef:
                  name: graspmap-db
                  key: url
            # API keys (optional Secret: without it the service is open).
            - name: GRASPMAP_API_KEYS
              valueFrom:
                secretKeyRef:
                  name: graspmap-api-keys
                  key: keys
                  optional: true
            # One engine thread per requested core.
            - name: GRASPMAP_THREADS
              value: "2"
            # Jobs this replica computes at once (each on the whole CPU pool).
            - name: GRASPMAP_JOB_WORKERS
              value: "1"
            # Connections to PostgreSQL per replica: workers + reaper +
            # listener + request handlers; replicas x this must stay below
            # the server's max_connections.
            - name: GRASPMAP_DB_POOL
              value: "8"
            # Seconds a chunk's lease lasts unrenewed: a killed replica's
            # chunks return to the queue after at most this long.
            - name: GRASPMAP_JOB_LEASE
              value: "15"
            # Configurations per chunk: the unit that is claimed, stored and
            # redone after a crash (about a second of one core by default).
            - name: GRASPMAP_JOB_CHUNK
              value: "1048576"
            - name: GRASPMAP_LOG_FORMAT
              value: json
            - name: RUST_LOG
              value: info
          resources:
            requests:
              cpu: "2"
              memory: 256Mi
            limits:
              memory: 1Gi
          # Ready only while the database answers and the queue has room:
          # the Service sends no requests to a replica that cannot take them.
          readinessProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          # Alive while the process answers at all (not tied to the database,
          # so an outage does not restart every replica).
          livenessProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          startupProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 2
            failureThreshold: 30
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
---
apiVersion: v1
kind: Service
metadata:
  name: graspmap
  labels:
    app.kubernetes.io/name: graspmap
spec:
  selector:
    app.kubernetes.io/name: graspmap
  ports:
    - name: http
      port: 80
      targetPort: http
---
# Keep at least two replicas through voluntary disruptions (node drains).
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: graspmap
spec:
  minAvailable: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: graspmap
