#!/bin/sh
# The pieces of one dam-break step (benchmarks/profile_step.py) at several commits, one after
# the other in one run: each commit checked out in a worktree ../wt-REV (made if missing), its
# code on PYTHONPATH, this checkout's profile script.
#
#   sh benchmarks/profile_commits.sh d13aa75 c7bae9b 421cab7 096101e 6bf4996 HEAD [-- --calls 10]
set -e
revs=""
while [ $# -gt 0 ] && [ "$1" != "--" ]; do revs="$revs $1"; shift; done
[ "$1" = "--" ] && shift
root=$(git rev-parse --show-toplevel)
for rev in $revs; do
    sha=$(git -C "$root" rev-parse --short=7 "$rev")
    tree="$root/../wt-$sha"
    [ -d "$tree" ] || git -C "$root" worktree add --detach "$tree" "$sha" >/dev/null
    echo "== commit $sha"
    PYTHONPATH="$tree" python "$root/benchmarks/profile_step.py" "$@"
done
