# cellplan on one host or a cluster. Scale the stateless planners with no other change:
#   docker compose -f deploy/docker-compose.yml up --scale ik=2 --scale path=4
# The gateway finds replicas through DNS: the service name resolves to one address per replica,
# and the gateway's client spreads calls over all of them (re-resolving as replicas come and go).
# Memory: every service has a container mem_limit and, set with it, a memory budget
# (<PREFIX>_MAX_MEMORY_MB) a quarter below it, so that work over the budget is refused with
# RESOURCE_EXHAUSTED before the kernel's OOM killer would end the container.
# CurveZMQ is on: make the keys once with `build/bin/cellplan keygen --dir deploy/keys` (gateway,
# services, probe and client pairs plus the two allow files). The gateway admits only the keys
# in gateway.allow (client, probe), ik/seq/path only those in services.allow (gateway, probe).
# A cell controller calls with `cellplan plan ... --curve-secret-key-file client.key
# --curve-server-key-file gateway.pub`.
name: cellplan

x-service: &service
  image: cellplan:latest
  build:
    context: ..
    dockerfile: deploy/Dockerfile
  env_file: cellplan.env
  restart: unless-stopped
  volumes:
    - ./keys:/etc/cellplan/keys:ro

services:
  ik:
    <<: *service
    command: ["cellplan-ik"]
    mem_limit: 1g
    environment:
      CELLPLAN_IK_ENDPOINT: tcp://0.0.0.0:5601
      CELLPLAN_IK_MAX_MEMORY_MB: "768"
      CELLPLAN_IK_CURVE_SECRET_KEY_FILE: /etc/cellplan/keys/services.key
      CELLPLAN_IK_CURVE_ALLOW_FILE: /etc/cellplan/keys/services.allow
    expose: ["5601"]
    volumes:
      - ./demo:/opt/cellplan/demo:ro
      - ./robots:/opt/cellplan/robots:ro
      - ./keys:/etc/cellplan/keys:ro
    healthcheck:
      test: ["CMD", "cellplan", "health", "tcp://127.0.0.1:5601", "--service", "cellplan.v1.IkService",
             "--curve-secret-key-file", "/etc/cellplan/keys/probe.key",
             "--curve-server-key-file", "/etc/cellplan/keys/services.pub"]
      interval: 5s
      timeout: 3s
      retries: 5

  sequencing:
    <<: *service
    command: ["cellplan-seq"]
    mem_limit: 1g
    environment:
      CELLPLAN_SEQ_ENDPOINT: tcp://0.0.0.0:5602
      CELLPLAN_SEQ_MAX_MEMORY_MB: "768"
      CELLPLAN_SEQ_CURVE_SECRET_KEY_FILE: /etc/cellplan/keys/services.key
      CELLPLAN_SEQ_CURVE_ALLOW_FILE: /etc/cellplan/keys/services.allow
    expose: ["5602"]
    healthcheck:
      test: ["CMD", "cellplan", "health", "tcp://127.0.0.1:5602", "--service", "cellplan.v1.SequencingService",
             "--curve-secret-key-file", "/etc/cellplan/keys/probe.key",
             "--curve-server-key-file", "/etc/cellplan/keys/services.pub"]
      interval: 5s
      timeout: 3s
      retries: 5

  path:
    <<: *service
    command: ["cellplan-path"]
    mem_limit: 2g
    environment:
      CELLPLAN_PATH_ENDPOINT: tcp://0.0.0.0:5603
      CELLPLAN_PATH_MAX_MEMORY_MB: "1536"
      CELLPLAN_PATH_CURVE_SECRET_KEY_FILE: /etc/cellplan/keys/services.key
      CELLPLAN_PATH_CURVE_ALLOW_FILE: /etc/cellplan/keys/services.allow
      CELLPLAN_PATH_CACHE_DIR: /var/cache/cellplan/roadmaps
      CELLPLAN_PATH_WARM_CELL: /opt/cellplan/demo/cell.yaml
    expose: ["5603"]
    volumes:
      - roadmaps:/var/cache/cellplan/roadmaps
      - ./demo:/opt/cellplan/demo:ro
      - ./robots:/opt/cellplan/robots:ro
      - ./keys:/etc/cellplan/keys:ro
    healthcheck:
      test: ["CMD", "cellplan", "health", "tcp://127.0.0.1:5603", "--service", "cellplan.v1.PathService",
             "--curve-secret-key-file", "/etc/cellplan/keys/probe.key",
             "--curve-server-key-file", "/etc/cellplan/keys/services.pub"]
      interval: 5s
      timeout: 3s
      retries: 5

  gateway:
    <<: *service
    command: ["cellplan-gateway"]
    mem_limit: 1g
    environment:
      CELLPLAN_GATEWAY_ENDPOINT: tcp://0.0.0.0:5600
      CELLPLAN_GATEWAY_MAX_MEMORY_MB: "768"
      CELLPLAN_GATEWAY_CURVE_SECRET_KEY_FILE: /etc/cellplan/keys/gateway.key
      CELLPLAN_GATEWAY_CURVE_ALLOW_FILE: /etc/cellplan/keys/gateway.allow
      CELLPLAN_GATEWAY_SERVICES_CURVE_SECRET_KEY_FILE: /etc/cellplan/keys/gateway.key
      CELLPLAN_GATEWAY_SERVICES_CURVE_SERVER_KEY_FILE: /etc/cellplan/keys/services.pub
      CELLPLAN_GATEWAY_IK_ENDPOINTS: tcp://ik:5601
      CELLPLAN_GATEWAY_SEQ_ENDPOINTS: tcp://sequencing:5602
      CELLPLAN_GATEWAY_PATH_ENDPOINTS: tcp://path:5603
    ports: ["5600:5600"]
    depends_on:
      ik: {condition: service_healthy}
      sequencing: {condition: service_healthy}
      path: {condition: service_healthy}
    healthcheck:
      test: ["CMD", "cellplan", "health", "tcp://127.0.0.1:5600", "--service", "cellplan.v1.Gateway",
             "--curve-secret-key-file", "/etc/cellplan/keys/probe.key",
             "--curve-server-key-file", "/etc/cellplan/keys/gateway.pub"]
      interval: 5s
      timeout: 3s
      retries: 5

volumes:
  roadmaps:
