# Prometheus scraping a mimic job (docs/DEPLOY.md, "Metrics"): the learner, the actors and the
# evaluator, each started with --metrics HOST:PORT (the ports below are the ones the example
# configs in deploy/etc/mimic/ suggest). One target per daemon; list every actor host.
global:
  scrape_interval: 15s
scrape_configs:
  - job_name: mimic-learner
    static_configs:
      - targets: ["127.0.0.1:9101"]
  - job_name: mimic-actor
    static_configs:
      - targets: ["127.0.0.1:9102"]
  - job_name: mimic-evaluator
    static_configs:
      - targets: ["127.0.0.1:9103"]
