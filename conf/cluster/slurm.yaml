# SLURM via dask-jobqueue: n_workers jobs, each running cores/threads_per_worker worker processes.
# Site defaults (interface, local directory, ...) may also come from ~/.config/dask/jobqueue.yaml.
kind: slurm
n_workers: 4             # jobs to submit
cores: 8                 # cores per job
threads_per_worker: 1
memory: 16GiB            # per job
walltime: "02:00:00"
queue: null              # partition; null = the site default
account: null
job_extra_directives: [] # extra #SBATCH lines, e.g. ["--constraint=cpu"]
python: null             # Python on the compute nodes; null = this interpreter
dashboard: true
start_timeout: 600.0     # [s] to wait for the jobs to start and connect
retries: 2
