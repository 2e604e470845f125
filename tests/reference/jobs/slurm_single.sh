#!/bin/bash
#SBATCH --job-name=rhomboid_row2
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=16
#SBATCH --time=12:00:00
#SBATCH --output=rhomboid_row2.%j.out
#SBATCH --partition=compute
#SBATCH --account=proj01

# erosim job "rhomboid_row2": 32 MPI rank(s); written by `erosim submit`, run as is.
set -euo pipefail
cd /scratch/erosim/runs/rhomboid_row2

export OMP_NUM_THREADS=1

# submitted again (after its time limit), the job goes on from the run's newest checkpoint
[ -e summary.json ] && exit 0
SCRIPT=$(erosim run --resume . --script-only)
if [ "$SCRIPT" != finished ]; then
  LOG=log.lammps; [ "$SCRIPT" = in.lammps ] || LOG="log.${SCRIPT%.lammps}.lammps"
  START=$SECONDS
  srun lmp -in "$SCRIPT" -log "$LOG" -nocite >> lammps.out 2>&1
  # finished: the marker erosim reads, and nothing to continue from (a checkpoint holds the target)
  MARKER=lammps.finished.json; [ "$SCRIPT" = in.lammps ] || MARKER="lammps.${SCRIPT%.lammps}.finished.json"
  printf '{"script": "%s", "nprocs": 32, "wall_seconds": %d, "launcher": "job"}\n' "$SCRIPT" \
    $((SECONDS - START)) > "$MARKER"
  rm -f checkpoint.a.restart checkpoint.b.restart
fi

erosim analyze . || echo "erosim: analysis failed, outputs kept in $PWD" >&2

