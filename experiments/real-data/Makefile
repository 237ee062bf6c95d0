# Generalization on recorded demonstrations (issue 15): leave-one-out on data/robotasks (four tasks
# of nine kinesthetic demos on a Franka Panda) with two task queries in turn, and on the synthetic
# valve stand-in of make-synthetic valve with its timing variation. Every method and option of
# lwr-generalize against three baselines built from the other demos: the nearest demo, the
# kernel-weighted mean and the plain mean. Every error twice: timed, against the left-out demo on
# its own time stamps (lwr-generalize --leave-one-out --loo-timed), and shape only, the left-out
# demo aligned to each prediction by dynamic time warping (--loo-shape, ALIGN_SCALE).
# Usage: make [-j2] [BIN=folder-of-tools] [OUT=build-folder] [variables below]
#   make table    results.csv and table.txt (the default)
#   make figures  the demonstrations of each dataset drawn by cdmp-plot (fig-DATASET.png)
# Everything is written under OUT, never into the source tree.

HERE := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
include $(HERE)/../common.mk

OUT ?= $(abspath $(HERE)/../../build/experiments/real-data)
# DATA: the robotasks folder (task CSVs in cm, endpoints.csv)
DATA ?= $(abspath $(HERE)/../../data/robotasks)
# TASKS: the robotasks tasks
TASKS ?= openbox bottle2shelf platestandingtolying pouring
# KINDS: the queries: start = the start position (3-D, cm); goal = the goal orientation as a
# rotation vector from the task's mean goal (3-D, rad)
KINDS ?= start goal
# VALVE_ANGLES: start angles of the valve stand-in's demos, degrees (8, like the real recordings)
VALVE_ANGLES ?= -45,-32,-19,-6,6,19,32,45
# SEED: seed of the valve stand-in's human variation and sensor noise
SEED ?= 20160101
# VALVE_RATE: Hz, sampling rate of the valve demos
VALVE_RATE ?= 200
# BASIS: empty for the tools' default number of basis functions
BASIS ?=
# ALIGN_SCALE: m, the length that counts as 1 rad in the shape errors' time warping (--align-scale)
ALIGN_SCALE ?= 0.1
# CONFIGS: the methods and options compared (see config_flags)
CONFIGS ?= paper linear gpr naive paper-start linear-start gpr-start \
  paper-dtw linear-dtw gpr-dtw naive-dtw paper-start-dtw linear-start-dtw gpr-start-dtw

# paper = the paper's method (constant local model, generalized start); -start = each left-out
# demo generalized for its own recorded start pose (start adaptation, --loo-start recorded);
# -dtw = the demos' phases aligned by dynamic time warping and their warp generalized
# (--align dtw --align-scale ALIGN_SCALE).
base_flags = $(if $(filter paper%,$(1)),--local-model constant,$(if $(filter linear%,$(1)),--local-model linear,$(if $(filter gpr%,$(1)),--local-model gpr,--method naive)))
config_flags = $(call base_flags,$(1)) $(if $(findstring -start,$(1)),--loo-start recorded,--loo-start generalized) \
  $(if $(filter %-dtw,$(1)),--align dtw) $(if $(BASIS),-N $(BASIS))
# VALVES: the valve stand-in with its human variation (valve-angle) and without (valve-flat)
VALVES ?= valve-angle valve-flat
DATASETS := $(foreach t,$(TASKS),$(foreach k,$(KINDS),$(t)-$(k))) $(VALVES)
task_of = $(firstword $(subst -, ,$(1)))
kind_of = $(lastword $(subst -, ,$(1)))

.PHONY: all table figures clean
all: table figures
table: $(OUT)/results.csv $(OUT)/table.txt
	@cat $(OUT)/table.txt
figures: $(foreach t,$(TASKS),$(OUT)/fig-$(t).png) $(foreach v,$(VALVES),$(OUT)/fig-$(v).png)

# The demonstrations as they were recorded: rotation angle from the start and to the goal,
# and position components, one curve per demo (cdmp-plot; the task CSVs are in cm).
FIG_VIEWS ?= angle,position
$(OUT)/fig-%.png: $(DATA)/%.csv $(TOOLS)
	@mkdir -p $(@D)
	$(CDMP_PLOT) $< --position-scale 0.01 --what $(FIG_VIEWS) --title '$* (data/robotasks)' -q -o $@
$(OUT)/fig-valve-%.png: $(OUT)/valve/db.h5 $(OUT)/valve/flat.h5
	$(CDMP_PLOT) $(call valve_db,valve-$*) --what $(FIG_VIEWS) --title 'valve stand-in ($*)' -q -o $@

# The query tables of the robotasks tasks (demo,s0,s1,s2).
$(OUT)/queries/%.csv: $(DATA)/endpoints.csv $(HERE)/queries.awk $(TOOLS)
	@mkdir -p $(@D)
	awk -v task=$(call task_of,$*) -v kind=$(call kind_of,$*) -f $(HERE)/queries.awk $< > $@.tmp && mv $@.tmp $@

# The valve stand-in with its human variation (own durations, uneven speed, tremor, noise), and
# without it (--no-variation: one duration and speed profile, no tremor or noise).
$(OUT)/valve/db.h5: $(TOOLS)
	@mkdir -p $(@D)
	$(MAKE_SYNTHETIC) valve --angles=$(VALVE_ANGLES) --rate $(VALVE_RATE) --seed $(SEED) \
	  --query-table $(OUT)/valve/db-queries.csv -o $@
$(OUT)/valve/flat.h5: $(TOOLS)
	@mkdir -p $(@D)
	$(MAKE_SYNTHETIC) valve --angles=$(VALVE_ANGLES) --rate $(VALVE_RATE) --seed $(SEED) \
	  --no-variation --query-table $(OUT)/valve/flat-queries.csv -o $@
valve_db = $(OUT)/valve/$(if $(filter valve-flat,$(1)),flat,db).h5

# One leave-one-out report per dataset and configuration.
define loo_rules
$(OUT)/loo/$(1)/$(2).csv: $(if $(filter valve-%,$(1)),$(call valve_db,$(1)),$(OUT)/queries/$(1).csv)
	@mkdir -p $$(@D)
	$(LWR_GENERALIZE) $(if $(filter valve-%,$(1)),$(call valve_db,$(1)),$(DATA)/$(call task_of,$(1)).csv \
	  --query-table $(OUT)/queries/$(1).csv --position-scale 0.01) \
	  --leave-one-out --loo-timed --loo-shape --align-scale $(ALIGN_SCALE) $(call config_flags,$(2)) -q -o $$@
endef
$(foreach d,$(DATASETS),$(foreach c,$(CONFIGS),$(eval $(call loo_rules,$(d),$(c)))))

LOO_FILES := $(foreach d,$(DATASETS),$(foreach c,$(CONFIGS),$(OUT)/loo/$(d)/$(c).csv))
$(OUT)/results.csv: $(LOO_FILES) $(HERE)/rows.awk
	awk -F, -f $(HERE)/rows.awk $(LOO_FILES) > $@.tmp && mv $@.tmp $@
$(OUT)/table.txt: $(OUT)/results.csv $(HERE)/table.awk
	{ awk -F, -v configs="$(CONFIGS)" -v kind=timed -f $(HERE)/table.awk $< && echo && \
	  awk -F, -v configs="$(CONFIGS)" -v kind=shape -f $(HERE)/table.awk $<; } > $@.tmp && mv $@.tmp $@

clean:
	rm -rf $(OUT)
