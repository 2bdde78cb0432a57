# The arlequin cluster: one coordinator (design service and store) and any number of workers (Compose file format 2.4: docker-compose 1.21+ or Compose v2).
#
#   cd deploy
#   cp arlequin.env.example arlequin.env        # then put a long random token in it
#   docker-compose up -d --scale worker=3
#
# Images: arlequin-coordinator:local and arlequin-worker:local (deploy/build-images.sh, or
# deploy/Dockerfile on a host with a registry); other tags via ARLEQUIN_COORDINATOR_IMAGE and
# ARLEQUIN_WORKER_IMAGE.
#
# Variables (from the shell or a .env file next to this file):
#   ARLEQUIN_PORT      host port of the coordinator's gRPC API (default 50051)
#   ARLEQUIN_BIND      host address the port is published on (default 0.0.0.0; 127.0.0.1 keeps
#                      the API off the network)
#   ARLEQUIN_ENV_FILE  the env file with ARLEQUIN_TOKEN, relative to this directory
#                      (default arlequin.env)
#
# Resource limits: none are set, so the containers share the host. To bound them, add under a
# service (Compose file format 2.4 keys, honoured by `docker-compose up` without swarm):
#   coordinator:  cpus: 1.0    mem_limit: 512m   # it races and stores but simulates nothing;
#                                                # its sled store caches at most 64 MiB
#   worker:       cpus: 2.0    mem_limit: 256m   # one simulation per slot; the default slot
#                                                # count follows the CPU limit (at least 1)
version: "2.4"

services:
  coordinator:
    image: ${ARLEQUIN_COORDINATOR_IMAGE:-arlequin-coordinator:local}
    # The image runs `/arlequin serve --listen 0.0.0.0:50051 --store /data/store`; the token
    # comes from ARLEQUIN_TOKEN in the env file.
    env_file: ${ARLEQUIN_ENV_FILE:-arlequin.env}
    ports:
      - "${ARLEQUIN_BIND:-0.0.0.0}:${ARLEQUIN_PORT:-50051}:50051"
    volumes:
      - store:/data
    healthcheck:
      # The health service needs no token; exit 0 only while the coordinator serves.
      test: ["CMD", "/arlequin", "health", "--addr", "127.0.0.1:50051"]
      interval: 5s
      timeout: 3s
      retries: 5
      start_period: 5s
    # SIGTERM: health turns NOT_SERVING, the batches in progress end, worker sessions close
    # (the workers keep retrying) and the store is flushed; unfinished jobs resume at start.
    stop_grace_period: 20s
    restart: unless-stopped

  worker:
    image: ${ARLEQUIN_WORKER_IMAGE:-arlequin-worker:local}
    # No container_name and no ports: `docker-compose up -d --scale worker=N` starts N of them.
    command: ["--coordinator", "http://coordinator:50051"]
    env_file: ${ARLEQUIN_ENV_FILE:-arlequin.env}
    depends_on:
      coordinator:
        condition: service_healthy
    restart: unless-stopped

volumes:
  # The coordinator's store: jobs, candidates, evaluations and results. Survives `down`;
  # `down -v` deletes it.
  store:
