# cellplan on one host or a cluster. Scale the stateless planners with no other change:
#   docker compose -f deploy/docker-compose.yml up --scale ik=2 --scale path=4
# The gateway finds replicas through DNS: the service name resolves to one address per replica,
# and the gateway's client spreads calls over all of them (re-resolving as replicas come and go).
name: cellplan

x-service: &service
  image: cellplan:latest
  build:
    context: ..
    dockerfile: deploy/Dockerfile
  env_file: cellplan.env
  restart: unless-stopped

services:
  ik:
    <<: *service
    command: ["cellplan-ik"]
    environment:
      CELLPLAN_IK_ENDPOINT: tcp://0.0.0.0:5601
    expose: ["5601"]
    volumes:
      - ./demo:/opt/cellplan/demo:ro
    healthcheck:
      test: ["CMD", "cellplan", "health", "tcp://127.0.0.1:5601", "--service", "cellplan.v1.IkService"]
      interval: 5s
      timeout: 3s
      retries: 5

  sequencing:
    <<: *service
    command: ["cellplan-seq"]
    environment:
      CELLPLAN_SEQ_ENDPOINT: tcp://0.0.0.0:5602
    expose: ["5602"]
    healthcheck:
      test: ["CMD", "cellplan", "health", "tcp://127.0.0.1:5602", "--service", "cellplan.v1.SequencingService"]
      interval: 5s
      timeout: 3s
      retries: 5

  path:
    <<: *service
    command: ["cellplan-path"]
    environment:
      CELLPLAN_PATH_ENDPOINT: tcp://0.0.0.0:5603
      CELLPLAN_PATH_CACHE_DIR: /var/cache/cellplan/roadmaps
      CELLPLAN_PATH_WARM_CELL: /opt/cellplan/demo/cell.yaml
    expose: ["5603"]
    volumes:
      - roadmaps:/var/cache/cellplan/roadmaps
      - ./demo:/opt/cellplan/demo:ro
    healthcheck:
      test: ["CMD", "cellplan", "health", "tcp://127.0.0.1:5603", "--service", "cellplan.v1.PathService"]
      interval: 5s
      timeout: 3s
      retries: 5

  gateway:
    <<: *service
    command: ["cellplan-gateway"]
    environment:
      CELLPLAN_GATEWAY_ENDPOINT: tcp://0.0.0.0:5600
      CELLPLAN_GATEWAY_IK_ENDPOINTS: tcp://ik:5601
      CELLPLAN_GATEWAY_SEQ_ENDPOINTS: tcp://sequencing:5602
      CELLPLAN_GATEWAY_PATH_ENDPOINTS: tcp://path:5603
    ports: ["5600:5600"]
    depends_on:
      ik: {condition: service_healthy}
      sequencing: {condition: service_healthy}
      path: {condition: service_healthy}
    healthcheck:
      test: ["CMD", "cellplan", "health", "tcp://127.0.0.1:5600", "--service", "cellplan.v1.Gateway"]
      interval: 5s
      timeout: 3s
      retries: 5

volumes:
  roadmaps:
