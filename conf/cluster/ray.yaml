# Ray tasks (ray.remote with max_retries). address: null starts a local Ray with n_workers CPUs;
# otherwise attach to a running cluster: auto, host:6379 or ray://host:10001.
kind: ray
address: null
n_workers: null          # CPUs of a local Ray; null = number of cores
threads_per_worker: 1    # CPUs per task
dashboard: false         # true starts the Ray dashboard (slower start)
retries: 2
