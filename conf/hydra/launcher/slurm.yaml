# SLURM through Hydra's submitit launcher (hydra-submitit-launcher): one job per multirun point,
#   gcpo train -m seed=0,1,2,3 resume=own hydra/launcher=slurm \
#       hydra.launcher.partition=<partition> hydra.sweep.dir=outputs/train/seeds
# submitit requeues a pre-empted or timed-out job (up to max_num_timeout times); with
# resume=own and a fixed hydra.sweep.dir the requeued job finds its own checkpoints/last.pt
# (written every train.checkpoint_every iterations) and continues from it.
defaults:
  - submitit_slurm
  - _self_

partition: null            # your cluster's partition (sinfo); null: the cluster's default
timeout_min: 720           # wall-clock limit per job
cpus_per_task: 8           # train.workers processes step the environments; give them the cores
mem_gb: 16
nodes: 1
tasks_per_node: 1
gpus_per_node: 0           # the pipeline runs on CPUs
max_num_timeout: 3         # resubmissions after a timeout or pre-emption
array_parallelism: 64      # at most this many jobs at once
