# A Ray cluster for deltarobot studies, in the format of Ray's cluster launcher
# (docs/studies.md, "On a Ray cluster"). From the root of this checkout:
#
#   ray up examples/ray-cluster.yaml            # head + 2 workers, deltarobot installed on each
#   ray exec examples/ray-cluster.yaml 'deltarobot montecarlo thesis-circle --n 10000 \
#       --vary mass_scale=0.2 --vary payload=0:0.5 --backend ray --ray-address auto \
#       --no-progress --out runs/mc'
#   ray rsync-down examples/ray-cluster.yaml runs/mc runs/mc
#   ray down examples/ray-cluster.yaml
#
# `ray up` ships this machine's Ray authentication token (~/.ray/auth_token, made if
# missing) to every node. AWS here; the other providers (gcp, azure, vsphere, ...) differ
# in `provider` and `node_config` only.

cluster_name: deltarobot

max_workers: 4
upscaling_speed: 1.0
idle_timeout_minutes: 10

provider:
  type: aws
  region: eu-central-1
  cache_stopped_nodes: false

auth:
  ssh_user: ubuntu

available_node_types:
  head:
    resources: {}
    node_config:
      InstanceType: c7i.2xlarge
      ImageId: ami-0123456789abcdef0 # replace: an Ubuntu 24.04 image of your region
  worker:
    min_workers: 2
    max_workers: 4
    resources: {}
    node_config:
      InstanceType: c7i.4xlarge # compute-bound: one Ray CPU per run batch
      ImageId: ami-0123456789abcdef0 # the same image as the head

head_node_type: head

# this checkout, copied to every node (run `ray up` from its root)
file_mounts:
  ~/deltarobot: .
rsync_exclude:
  - .venv
  - .git
  - runs
  - "**/__pycache__"

# every node: the same Python, NumPy, numba and deltarobot, so every node computes the
# same numbers; ray comes with the extra
setup_commands:
  - sudo apt-get -qq update && sudo apt-get -qq install -y python3-venv
  - test -x ~/venv/bin/python || python3 -m venv ~/venv
  - ~/venv/bin/pip install --quiet -e "$HOME/deltarobot[ray]"
  - grep -qx 'source ~/venv/bin/activate' ~/.bashrc || echo 'source ~/venv/bin/activate' >> ~/.bashrc

# the nodes are this cluster's own: `ray stop` ends whatever Ray ran on them before
head_start_ray_commands:
  - ray stop
  - ulimit -n 65536; ray start --head --port=6379 --autoscaling-config=~/ray_bootstrap_config.yaml --disable-usage-stats

worker_start_ray_commands:
  - ray stop
  - ulimit -n 65536; ray start --address=$RAY_HEAD_IP:6379
