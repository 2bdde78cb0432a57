# The arlequin cluster on Docker Swarm: one coordinator pinned to the node that holds its store,
# and a scalable service of workers (Compose file format 3.8, for `docker stack deploy`).
#
#   docker swarm init                                       # once, on the first manager
#   docker node update --label-add arlequin.store=true NODE # the node that keeps the store
#   od -An -tx1 -N32 /dev/urandom | tr -d ' \n' | docker secret create arlequin_token -
#   docker stack deploy -c deploy/swarm/stack.yml arlequin
#   docker service scale arlequin_worker=8
#
# Images: arlequin-coordinator:local and arlequin-worker:local (deploy/build-images.sh). Swarm
# does not copy images between nodes: on several nodes, push them to a registry and set
# ARLEQUIN_COORDINATOR_IMAGE and ARLEQUIN_WORKER_IMAGE (and deploy with --with-registry-auth).
#
# Variables, read by `docker stack deploy` from its environment:
#   ARLEQUIN_PORT          port of the coordinator on its node (default 50051; every interface)
#   ARLEQUIN_WORKERS       number of workers (default 3)
#   ARLEQUIN_WORKER_CPUS   CPU limit of each worker (default 2.0); its slots follow it (rounded
#                          down, at least 1)
#   ARLEQUIN_TOKEN_SECRET  name of the Docker secret holding the token (default arlequin_token)
#   ARLEQUIN_STORE_LABEL   node label value of the store's node (default true:
#                          node.labels.arlequin.store == true)
version: "3.8"

services:
  coordinator:
    image: ${ARLEQUIN_COORDINATOR_IMAGE:-arlequin-coordinator:local}
    # The image runs `/arlequin serve --listen 0.0.0.0:50051 --store /data/store`; the token
    # comes from the secret, through ARLEQUIN_TOKEN_FILE.
    environment:
      ARLEQUIN_TOKEN_FILE: /run/secrets/arlequin_token
      ARLEQUIN_LOG: info
    secrets:
      - source: arlequin_token
        target: arlequin_token
        uid: "10001"
        gid: "10001"
        mode: 0400
    ports:
      # Host mode: the port opens on the coordinator's node only, without the routing mesh (the
      # coordinator never moves off that node anyway). Clients dial NODE:50051.
      - target: 50051
        published: ${ARLEQUIN_PORT:-50051}
        protocol: tcp
        mode: host
    volumes:
      - store:/data
    networks:
      - arlequin
    healthcheck:
      # The health service needs no token; exit 0 only while the coordinator serves.
      test: ["CMD", "/arlequin", "health", "--addr", "127.0.0.1:50051"]
      interval: 5s
      timeout: 3s
      retries: 5
      start_period: 10s
    # SIGTERM: health turns NOT_SERVING, the batches in progress end, the store is flushed;
    # unfinished jobs resume at the next start.
    stop_grace_period: 20s
    deploy:
      mode: replicated
      replicas: 1 # never more: one store, one writer
      # The workers' `coordinator` resolves to the task's own address (no virtual IP): a single
      # replica needs no load balancing, its long-lived gRPC streams go straight to it, and no
      # IPVS is needed in the kernel.
      endpoint_mode: dnsrr
      placement:
        # A local volume lives on one node: the coordinator must always come back to it.
        constraints:
          - node.labels.arlequin.store == ${ARLEQUIN_STORE_LABEL:-true}
      resources:
        # It races and stores but simulates nothing; its store caches at most 64 MiB.
        limits:
          cpus: "1.0"
          memory: 512M
        reservations:
          cpus: "0.25"
          memory: 64M
      restart_policy:
        condition: any
        delay: 2s
      update_config:
        # The old task stops (and flushes the store) before the new one opens it.
        parallelism: 1
        order: stop-first
        failure_action: rollback
        monitor: 30s
      rollback_config:
        parallelism: 1
        order: stop-first

  worker:
    image: ${ARLEQUIN_WORKER_IMAGE:-arlequin-worker:local}
    command: ["--coordinator", "http://coordinator:50051", "--token-file", "/run/secrets/arlequin_token"]
    environment:
      ARLEQUIN_LOG: info
    secrets:
      - source: arlequin_token
        target: arlequin_token
        uid: "10001"
        gid: "10001"
        mode: 0400
    networks:
      - arlequin
    # SIGTERM: the worker closes its stream (its runs go back to the queue) and exits in a second.
    stop_grace_period: 5s
    deploy:
      mode: replicated
      replicas: ${ARLEQUIN_WORKERS:-3}
      resources:
        # One simulation per slot; a worker process uses a few MiB.
        limits:
          cpus: "${ARLEQUIN_WORKER_CPUS:-2.0}"
          memory: 256M
        reservations:
          cpus: "0.05"
          memory: 32M
      restart_policy:
        # A crashed or killed worker is replaced by a new task.
        condition: any
        delay: 2s
      update_config:
        # Workers are stateless: start the new ones first, a few at a time.
        parallelism: 2
        delay: 5s
        order: start-first
        failure_action: rollback
      rollback_config:
        parallelism: 2
        order: start-first

networks:
  arlequin:
    driver: overlay
    # Lets one-off containers (`docker run --network arlequin_arlequin ...`) reach the coordinator.
    attachable: true

volumes:
  # The coordinator's store, a local volume on its node: jobs, candidates, evaluations and
  # results. It survives `docker stack rm`; `docker volume rm arlequin_store` deletes it.
  store: {}

secrets:
  arlequin_token:
    # Made beforehand with `docker secret create`, so that the token is in no file here.
    external: true
    name: ${ARLEQUIN_TOKEN_SECRET:-arlequin_token}
