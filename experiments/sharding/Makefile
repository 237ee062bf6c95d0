# Fitting and generalizing a database in shards, with make -j (or GNU parallel, or one machine a
# shard), merged deterministically; `make check` proves the merged results identical to one
# process over everything. No scheduler of our own: make decides what runs where.
#   shards/shard-K.csv   SHARDS files of PER_SHARD demos each, disjoint and uniquely named
#                        (make-synthetic --name-prefix); in real use, the recordings themselves
#   fit/shard-K.json     each shard fitted by its own cdmp-fit
#   dmps.json            the shard DMP files merged in shard order (jq)
#   queries/chunk-K.csv  the QUERIES queries split into CHUNKS named chunks
#   gen/chunk-K.json     each chunk generalized by its own lwr-generalize over the whole database
#   generalized.json     the chunks merged in chunk order
# Usage: make [-j2] [BIN=folder-of-tools] [OUT=build-folder] [variables below] [check]

HERE := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
include $(HERE)/../common.mk

OUT ?= $(abspath $(HERE)/../../build/experiments/sharding)
# SHARDS files of PER_SHARD demos; their goal angles spread evenly over [0, 90] degrees
SHARDS ?= 4
PER_SHARD ?= 6
# CHUNKS of the QUERIES generalization queries (angles spread evenly over [1, 89] degrees)
CHUNKS ?= 3
QUERIES ?= 12
RATE ?= 200
BASIS ?= 20
JQ ?= jq

SHARD_IDS := $(shell seq 0 $$(($(SHARDS) - 1)))
CHUNK_IDS := $(shell seq 0 $$(($(CHUNKS) - 1)))
SHARD_FILES := $(foreach k,$(SHARD_IDS),$(OUT)/shards/shard-$(k).csv)
FIT_FILES := $(foreach k,$(SHARD_IDS),$(OUT)/fit/shard-$(k).json)
GEN_FILES := $(foreach k,$(CHUNK_IDS),$(OUT)/gen/chunk-$(k).json)
# shard K holds demos K*PER_SHARD ... of SHARDS*PER_SHARD evenly spaced angles
angle = $(shell awk 'BEGIN { printf "%.17g", 90 * ($(1)) / ($(SHARDS) * $(PER_SHARD) - 1) }')
# MERGE: DMP files merged in the order given (merge-dmps.jq: same header, DMPs concatenated,
# provenance dropped, names unique).
MERGE = $(JQ) -s -f $(HERE)/merge-dmps.jq
FIT_FLAGS = -N $(BASIS) --no-provenance
GEN_FLAGS = -N $(BASIS) --no-provenance --quiet

.PHONY: all check clean
.SECONDARY:
all: $(OUT)/dmps.json $(OUT)/generalized.json

$(OUT)/shards/shard-%.csv: $(TOOLS)
	@mkdir -p $(@D)
	$(MAKE_SYNTHETIC) slerp --rate $(RATE) --count $(PER_SHARD) --name-prefix s$*_ \
	  --angle-min $(call angle,$* * $(PER_SHARD)) \
	  --angle-max $(call angle,$* * $(PER_SHARD) + $(PER_SHARD) - 1) \
	  --query-table $(OUT)/shards/shard-$*-queries.csv -o $@
$(OUT)/shards/shard-%-queries.csv: $(OUT)/shards/shard-%.csv ;

# Fitting: one process per shard, independent of the others.
$(OUT)/fit/shard-%.json: $(OUT)/shards/shard-%.csv
	@mkdir -p $(@D)
	$(CDMP_FIT) $< $(FIT_FLAGS) -o $@
$(OUT)/dmps.json: $(FIT_FILES)
	$(MERGE) $^ >$@.tmp && mv $@.tmp $@

# Generalization needs the whole database in one process (its neighbours of any query may be in
# any shard): the database is the shards' union, the queries are what is split.
# UNION: CSV files with the same header, as one: comments dropped, the first file's header kept.
UNION = awk 'FNR == 1 { header = 1 } /^\#/ { next } header { header = 0; if (NR != FNR) next } { print }'
$(OUT)/db.csv: $(SHARD_FILES)
	$(UNION) $^ >$@.tmp && mv $@.tmp $@
$(OUT)/db-queries.csv: $(SHARD_FILES)
	$(UNION) $(foreach k,$(SHARD_IDS),$(OUT)/shards/shard-$(k)-queries.csv) >$@.tmp && mv $@.tmp $@
$(OUT)/queries.csv: $(TOOLS)
	@mkdir -p $(@D)
	awk 'BEGIN { print "name,s0"; for (i = 0; i < $(QUERIES); i++) \
	  printf "query_%02d,%.17g\n", i, 1 + 88 * i / ($(QUERIES) - 1) }' >$@
$(OUT)/queries/chunk-%.csv: $(OUT)/queries.csv
	@mkdir -p $(@D)
	awk -v k=$* -v n=$(CHUNKS) -v q=$(QUERIES) 'NR == 1 || int((NR - 2) * n / q) == k' $< >$@
$(OUT)/gen/chunk-%.json: $(OUT)/queries/chunk-%.csv $(OUT)/db.csv $(OUT)/db-queries.csv
	@mkdir -p $(@D)
	$(LWR_GENERALIZE) $(OUT)/db.csv --query-table $(OUT)/db-queries.csv --queries $< $(GEN_FLAGS) -o $@
# Chunks are contiguous runs of queries.csv: merged in chunk order, they keep its order.
$(OUT)/generalized.json: $(GEN_FILES)
	$(MERGE) $^ >$@.tmp && mv $@.tmp $@

# One process over everything, for comparison.
$(OUT)/single/dmps.json: $(OUT)/db.csv
	@mkdir -p $(@D)
	$(CDMP_FIT) $< $(FIT_FLAGS) -o $@
$(OUT)/single/generalized.json: $(OUT)/db.csv $(OUT)/db-queries.csv $(OUT)/queries.csv
	@mkdir -p $(@D)
	$(LWR_GENERALIZE) $< --query-table $(OUT)/db-queries.csv --queries $(OUT)/queries.csv $(GEN_FLAGS) -o $@

# The merged files hold the same DMPs, in the same order, as one process writes (compared after
# jq's canonical printing, since jq prints numbers its own way; the values are the same doubles).
check: $(OUT)/dmps.json $(OUT)/generalized.json $(OUT)/single/dmps.json $(OUT)/single/generalized.json
	$(JQ) -S . $(OUT)/dmps.json >$(OUT)/a.json && $(JQ) -S . $(OUT)/single/dmps.json >$(OUT)/b.json
	cmp $(OUT)/a.json $(OUT)/b.json
	$(JQ) -S . $(OUT)/generalized.json >$(OUT)/a.json && $(JQ) -S . $(OUT)/single/generalized.json >$(OUT)/b.json
	cmp $(OUT)/a.json $(OUT)/b.json
	@echo "sharding: merged fits and generalizations equal one process's"

clean:
	rm -rf $(OUT)
