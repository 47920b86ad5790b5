#!/bin/sh
# Seed the fuzz corpora from the test fixtures (the corpora are not committed).
set -e
cd "$(dirname "$0")"
data=../crates/amray/tests/data
mkdir -p corpus/plotfile_header corpus/plotfile_cell_header corpus/plotfile_fab
for d in "$data"/*/; do
    n=$(basename "$d")
    cp "$d/Header" "corpus/plotfile_header/$n"
    for c in "$d"/Level_*/Cell_H; do
        l=$(basename "$(dirname "$c")")
        cp "$c" "corpus/plotfile_cell_header/${n}_$l"
    done
    for f in "$d"/Level_*/Cell_D_*; do
        l=$(basename "$(dirname "$f")")
        head -c 300 "$f" > "corpus/plotfile_fab/${n}_${l}_$(basename "$f")"
    done
done
# The whole-reader target: Header \0\0 Level_0/Cell_H \0\0 Level_0/Cell_D_00000.
mkdir -p corpus/plotfile_read
for d in "$data"/*/; do
    n=$(basename "$d")
    { cat "$d/Header"; printf '\0\0'; cat "$d/Level_0/Cell_H"; printf '\0\0'; cat "$d/Level_0/Cell_D_00000"; } \
        > "corpus/plotfile_read/$n"
done
