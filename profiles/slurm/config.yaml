# Runs on a SLURM cluster: one SLURM job per workflow job, resources (threads, mem_mb,
# runtime) taken from each rule. Cluster specifics belong here and nowhere else.
#
#   snakemake --profile profiles/slurm [targets]
#
# Set the partition (and account, where the cluster wants one) for your cluster, e.g.
#   default-resources: [slurm_partition=compute, slurm_account=myproject]
# The solver initialises MPI: where the cluster's slurm.conf has no MpiDefault=pmix, add
#   slurm_extra="'--mpi=pmix'"
# to the default resources.
executor: slurm
jobs: 100
# Clusters without SLURM accounting (no sacct) are polled with squeue.
slurm-status-command: squeue
keep-going: true
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true
latency-wait: 30
