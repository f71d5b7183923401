# An existing Dask scheduler, e.g. started with `dask scheduler` + `dask worker tcp://host:8786`.
# Usage: railsweep ... cluster=address cluster.address=tcp://host:8786
kind: address
address: null            # required: tcp://host:port
n_workers: null          # workers to wait for before starting; null = at least one
start_timeout: 300.0     # [s]
retries: 2
