# Dask LocalCluster on this machine: one worker process per core, one thread each.
kind: local
n_workers: null          # null = number of cores
threads_per_worker: 1
dashboard: true          # needs bokeh; the link is printed at start
profile: false           # Dask's worker profiler (dashboard Profile page); costs throughput
retries: 2               # reruns of a failed batch (exception or dead worker)
