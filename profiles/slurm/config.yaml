# Runs on a SLURM cluster: one SLURM job per workflow job, resources (threads, mem_mb,
# runtime) taken from each rule. Cluster specifics belong here and nowhere else.
#
#   snakemake --profile profiles/slurm [targets]
#
# Set the partition (and account, where the cluster wants one) for your cluster, e.g.
#   default-resources: [slurm_partition=compute, slurm_account=myproject]
# The solver initialises MPI, and Debian's Open MPI starts under srun through PMIx only
# (srun --mpi=pmix; with pmi2 or none MPI_Init fails). Each job of one process runs in the
# executor's srun -n1, with the cluster's MpiDefault: its slurm.conf needs MpiDefault=pmix
# (sbatch has no --mpi, so slurm_extra cannot set it). The MPI solves ask for PMIx
# themselves (mpi_launcher below).
executor: slurm
jobs: 100
# Clusters without SLURM accounting (no sacct) are polled with squeue.
slurm-status-command: squeue
keep-going: true
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true
latency-wait: 30
# A case's solve on more than one MPI process (parallel.processes) is an MPI job of the
# executor: sbatch --ntasks=N --cpus-per-task=1, and srun inside the job starts the N
# processes. The count must be given (-n): the executor hides the allocation's from the
# job's shell. (A --config on the command line replaces this one: repeat it there.)
config:
  mpi_launcher: "srun --mpi=pmix -n {processes}"
# Ahead of a solve job's time limit (its rule's runtime), SLURM sends SIGTERM to every
# process of its job steps (sbatch --signal=TERM@600: 600 s before; without "B:", which
# would signal the batch shell alone, and reach neither the executor's srun -n1 step nor
# the MPI solve's srun step, where the solver runs). The solver finishes its step, writes
# its checkpoint and exits 6 (Snakemake and run_solver.sh wait for it); the job fails, and
# the next run of the workflow goes on from the checkpoint. 600 s leaves time for a slow
# step and the checkpoint (SLURM may signal up to 60 s early), before SLURM's own SIGTERM
# and SIGKILL at the limit.
set-resources:
  solve:
    slurm_extra: "'--signal=TERM@600'"
