# PBS Pro / Torque via dask-jobqueue (job script checked in tests; not run against a real PBS).
kind: pbs
n_workers: 4             # jobs to submit
cores: 8                 # cores per job (ncpus)
threads_per_worker: 1
memory: 16GiB            # per job
walltime: "02:00:00"
queue: null
account: null            # project (-A)
job_extra_directives: [] # extra #PBS lines, e.g. ["-l place=scatter"]
python: null
dashboard: true
start_timeout: 600.0     # [s]
retries: 2
