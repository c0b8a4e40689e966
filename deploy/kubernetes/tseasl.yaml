# tseasl on Kubernetes: replicas of tseasl-server (the image of deploy/container/Containerfile)
# behind a Service, with what a long-lived gRPC stream needs from a rollout. Before applying:
#
#   kubectl create configmap tseasl-config --from-file=config.yaml=deploy/config/default.yaml
#   kubectl create secret generic tseasl-tls --from-file=tls.crt=pki/server.pem \
#       --from-file=tls.key=pki/server.key --from-file=ca.crt=pki/ca.pem
#   kubectl apply -f deploy/kubernetes/tseasl.yaml
#
# The server's own TLS serves the robots (their bearer tokens or certificates reach it unchanged).
# A robot whose pod goes away (a rollout, a scale-down, a node drain) is told to move when the
# pod drains on SIGTERM, and its client resumes on another pod with the trajectory it follows.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: tseasl-server
  labels: {app.kubernetes.io/name: tseasl-server}
spec:
  replicas: 3
  selector:
    matchLabels: {app.kubernetes.io/name: tseasl-server}
  strategy:
    # One pod at a time, a new one ready before an old one drains.
    type: RollingUpdate
    rollingUpdate: {maxSurge: 1, maxUnavailable: 0}
  template:
    metadata:
      labels: {app.kubernetes.io/name: tseasl-server}
      annotations: {prometheus.io/scrape: "true", prometheus.io/port: "9090"}
    spec:
      # Above server.drain_timeout_s (5 s in deploy/config/default.yaml): running cycles finish and
      # the robots are told to move before the kubelet's SIGKILL.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: server
          image: tseasl-server:latest
          imagePullPolicy: IfNotPresent
          env:
            - name: POD_NAME
              valueFrom: {fieldRef: {fieldPath: metadata.name}}
          args:
            - --config=/etc/tseasl/config/config.yaml
            - --listen=0.0.0.0:50051
            - --metrics-listen=0.0.0.0:9090
            - --tls-cert=/etc/tseasl/tls/tls.crt
            - --tls-key=/etc/tseasl/tls/tls.key
            - --replica-id=$(POD_NAME)
          ports:
            - {name: grpc, containerPort: 50051, protocol: TCP}
            - {name: metrics, containerPort: 9090, protocol: TCP}
          # gRPC health (grpc.health.v1) through the server's TLS: Kubernetes' built-in grpc probe
          # speaks plaintext only, so the image's `tseasl health` asks. A draining pod answers
          # NOT_SERVING and leaves the Service's endpoints at once.
          readinessProbe:
            exec:
              command: [/opt/tseasl/bin/tseasl, health, --server=127.0.0.1:50051, --tls-ca=/etc/tseasl/tls/ca.crt,
                        --tls-server-name=tseasl-server, --timeout=2]
            periodSeconds: 5
            timeoutSeconds: 3
            failureThreshold: 1
          livenessProbe:
            exec:
              command: [/opt/tseasl/bin/tseasl, health, --server=127.0.0.1:50051, --tls-ca=/etc/tseasl/tls/ca.crt,
                        --tls-server-name=tseasl-server, --timeout=2]
            initialDelaySeconds: 10
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          resources:
            # One planning thread per core (server.planning_threads: 2 in the default config).
            requests: {cpu: "2", memory: 1Gi}
            limits: {memory: 4Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: config, mountPath: /etc/tseasl/config, readOnly: true}
            - {name: tls, mountPath: /etc/tseasl/tls, readOnly: true}
      volumes:
        - name: config
          configMap: {name: tseasl-config}
        - name: tls
          secret: {secretName: tseasl-tls, defaultMode: 0400}
---
# Robots reach any pod through this name. A ClusterIP Service balances connections, not streams:
# every robot process should have its own connection (the SDK's Client does), and a robot that
# loses its pod reconnects to another.
apiVersion: v1
kind: Service
metadata:
  name: tseasl-server
  labels: {app.kubernetes.io/name: tseasl-server}
spec:
  type: ClusterIP
  selector: {app.kubernetes.io/name: tseasl-server}
  ports:
    - {name: grpc, port: 50051, targetPort: grpc, protocol: TCP, appProtocol: grpc}
---
# The pods' addresses under one DNS name, for clients that spread their robots themselves
# (dns:///tseasl-server-pods:50051 connects to the first that answers and moves on when it fails).
apiVersion: v1
kind: Service
metadata:
  name: tseasl-server-pods
  labels: {app.kubernetes.io/name: tseasl-server}
spec:
  clusterIP: None
  selector: {app.kubernetes.io/name: tseasl-server}
  ports:
    - {name: grpc, port: 50051, targetPort: grpc, protocol: TCP, appProtocol: grpc}
---
# Voluntary disruptions (node drains, cluster upgrades) take one pod at a time.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: tseasl-server
spec:
  maxUnavailable: 1
  selector:
    matchLabels: {app.kubernetes.io/name: tseasl-server}
---
# More pods when the planning threads are busy. Scaling down moves robots (each resumes on
# another pod), so it waits for the load to stay low.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: tseasl-server
spec:
  scaleTargetRef: {apiVersion: apps/v1, kind: Deployment, name: tseasl-server}
  minReplicas: 3
  maxReplicas: 12
  metrics:
    - type: Resource
      resource:
        name: cpu
        target: {type: Utilization, averageUtilization: 60}
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
      policies: [{type: Pods, value: 1, periodSeconds: 120}]
