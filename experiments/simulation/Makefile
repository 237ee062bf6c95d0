# The paper's simulation experiment (Kramberger et al. 2016, Sec. V-A, Figs. 2-4), with the tools
# of cdmp in shell pipelines:
#   make-synthetic slerp   the 11 minimum-jerk SLERP demos and the exact trajectory of every query
#   lwr-generalize         generalization to the midpoints between neighbouring demos
#   cdmp-fit | cdmp-run    the nearest demo's DMP, for the database's difference vectors of Fig. 3
#   quat-diff              the error of Eq. 9 at every sample
# Usage: make [-j2] [BIN=folder-of-tools] [OUT=build-folder] [variables below]
#   make table    the numbers only (results.csv, table.txt); make figures; make all (both)
# Everything is written under OUT, never into the source tree.

HERE := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
include $(HERE)/../common.mk

OUT ?= $(abspath $(HERE)/../../build/experiments/simulation)
# COUNT: demos; their goal angles spread evenly over [ANGLE_MIN, ANGLE_MAX] degrees
COUNT ?= 11
ANGLE_MIN ?= 0
ANGLE_MAX ?= 90
# DURATION: s, every demo
DURATION ?= 2
# RATE: Hz, sampling rate of the demos
RATE ?= 500
# DT: s, step of the generalized rollouts; the truths are sampled at 1/DT
DT ?= 0.002
# INTEGRATOR: of the generalized rollouts, rk4 (its error at DT is far below the
# generalization's own) or euler (the paper's Eq. 11, whose error at 2 ms dominates the interior
# queries)
INTEGRATOR ?= rk4
# BASIS: Gaussian basis functions of every DMP
BASIS ?= 50
# BW_FACTORS: bandwidths h, in units of the query spacing (2 is lwr-generalize's default)
BW_FACTORS ?= 1.5 2 3
# FIG_BW: the bandwidth factor of the figures and the per-query table
FIG_BW ?= 2
# FIG3_QUERY: index of the query whose difference vectors Fig. 3 shows (q04 = 40.5 deg)
FIG3_QUERY ?= 4
METHODS := constant linear naive

SYNTH := slerp --count $(COUNT) --angle-min $(ANGLE_MIN) --angle-max $(ANGLE_MAX) --duration $(DURATION)
SPACING := $(shell awk 'BEGIN { printf "%.17g", ($(ANGLE_MAX) - ($(ANGLE_MIN))) / ($(COUNT) - 1) }')
TRUTH_RATE := $(shell awk 'BEGIN { printf "%.17g", 1 / $(DT) }')
QUERIES := $(shell awk 'BEGIN { for (i = 0; i < $(COUNT) - 1; i++) printf "q%02d ", i }')
LAST_Q := $(lastword $(QUERIES))
VARIANTS := $(foreach f,$(BW_FACTORS),$(foreach m,$(METHODS),$(m)-bw$(f)))
# the angle of a query, read when a recipe runs (queries.csv exists by then)
angle_of = $(shell awk -F, '$$1 == "$(1)" { print $$2 }' $(OUT)/queries.csv 2>/dev/null)
method_flags = $(if $(filter naive,$(1)),--method naive,--local-model $(1))

.PHONY: all table figures clean
all: table figures
table: $(OUT)/results.csv $(OUT)/table.txt
	@cat $(OUT)/table.txt
figures: $(foreach f,fig2-quaternions fig3-difference-vectors fig4-errors fig-methods,$(OUT)/$(f).png)

# The database (HDF5 for the tools, CSV for the plots) and its query table.
$(OUT)/db.h5: $(TOOLS)
	@mkdir -p $(@D)
	$(MAKE_SYNTHETIC) $(SYNTH) --rate $(RATE) --query-table $(OUT)/db-queries.csv -o $@
$(OUT)/db.csv: $(OUT)/db.h5
	$(MAKE_SYNTHETIC) $(SYNTH) --rate $(RATE) -o $@
$(OUT)/db-queries.csv: $(OUT)/db.h5

# The queries: the midpoints between neighbouring demos.
$(OUT)/queries.csv: $(TOOLS)
	@mkdir -p $(@D)
	awk 'BEGIN { print "name,angle"; for (i = 0; i < $(COUNT) - 1; i++) \
	  printf "q%02d,%.17g\n", i, $(ANGLE_MIN) + (i + 0.5) * $(SPACING) }' > $@.tmp && mv $@.tmp $@

# The exact trajectory of each query.
$(OUT)/truth/%.csv: $(OUT)/queries.csv
	@mkdir -p $(@D)
	$(MAKE_SYNTHETIC) $(SYNTH) --rate $(TRUTH_RATE) --no-provenance \
	  --truth $$(awk -F, '$$1 == "$*" { print $$2 }' $<) -o $@

# One variant = a method (constant, linear: the local model of the paper's method; naive: the
# quaternion components regressed and normalized) at one bandwidth. Its rollouts, then per query
# the per-sample error (Eq. 9) against the truth, then one row per query:
# method,bw_factor,bandwidth_deg,query,angle_deg,where,max_err_rad,norm_dev
define variant_rules
$(OUT)/$(1)-bw$(2)/gen.csv: $(OUT)/db.h5 $(OUT)/queries.csv
	@mkdir -p $$(@D)
	$(LWR_GENERALIZE) $(OUT)/db.h5 --queries $(OUT)/queries.csv $(call method_flags,$(1)) \
	  --bandwidth $$$$(awk 'BEGIN { printf "%.17g", $(2) * $(SPACING) }') -N $(BASIS) -q \
	  --dt $(DT) --integrator $(INTEGRATOR) --trajectory $$@ -o $(OUT)/$(1)-bw$(2)/gen.json
$(OUT)/$(1)-bw$(2)/rows.csv: $(OUT)/$(1)-bw$(2)/gen.csv $(foreach q,$(QUERIES),$(OUT)/truth/$(q).csv)
	@set -e; d=$(OUT)/$(1)-bw$(2); : > $$@.tmp; \
	for q in $(QUERIES); do \
	  $(QUAT_DIFF) --no-provenance --demo $$$$q --per-sample $$$$d/err-$$$$q.csv $$$$d/gen.csv $(OUT)/truth/$$$$q.csv >/dev/null; \
	  err=$$$$($(COLMAX) -v col=d_rad $$$$d/err-$$$$q.csv | cut -d' ' -f1); \
	  nd=$$$$($(COLMAX) -v col=t -v demo=$$$$q $$$$d/gen.csv | cut -d' ' -f2); \
	  angle=$$$$(awk -F, -v n=$$$$q '$$$$1 == n { print $$$$2 }' $(OUT)/queries.csv); \
	  where=interior; case $$$$q in q00|$(LAST_Q)) where=edge;; esac; \
	  echo "$(1),$(2),$$$$(awk 'BEGIN { printf "%.6g", $(2) * $(SPACING) }'),$$$$q,$$$$angle,$$$$where,$$$$err,$$$$nd" >> $$@.tmp; \
	done; mv $$@.tmp $$@
endef
$(foreach f,$(BW_FACTORS),$(foreach m,$(METHODS),$(eval $(call variant_rules,$(m),$(f)))))

$(OUT)/results.csv: $(foreach v,$(VARIANTS),$(OUT)/$(v)/rows.csv)
	{ echo "method,bw_factor,bandwidth_deg,query,angle_deg,where,max_err_rad,norm_dev"; cat $^; } > $@.tmp && mv $@.tmp $@
$(OUT)/table.txt: $(OUT)/results.csv $(HERE)/table.awk
	awk -F, -v fig_bw=$(FIG_BW) -f $(HERE)/table.awk $< > $@.tmp && mv $@.tmp $@

# Figure data: quaternion components (Fig. 2), difference vectors (Fig. 3), errors (Fig. 4).
FIG_V := constant-bw$(FIG_BW)
FIG3_Q := $(word $(shell expr $(FIG3_QUERY) + 1),$(QUERIES))
$(OUT)/plot/db-q.dat: $(OUT)/db.csv
	@mkdir -p $(@D)
	$(BLOCKS) -v cols=t,qw,qx,qy,qz $< > $@
$(OUT)/plot/gen-q.dat: $(OUT)/$(FIG_V)/gen.csv
	@mkdir -p $(@D)
	$(BLOCKS) -v cols=t,qw,qx,qy,qz $< > $@
# Fig. 3: lwr-generalize --difference-vectors gives, for the query, the nearest demo k (the first
# on a tie) and the fitted r(x) of Eq. 21 (red). The database's difference vectors to k (blue)
# are recomputed for every demo, not only those in the kernel: k's DMP by cdmp-fit | cdmp-run at
# the demos' rate (every demo lasts DURATION, so equal time is equal phase), then lib/diffvec.awk.
$(OUT)/plot/dv.csv: $(OUT)/db.h5 $(OUT)/queries.csv
	@mkdir -p $(@D)
	$(LWR_GENERALIZE) $(OUT)/db.h5 --query $(call angle_of,$(FIG3_Q)) -N $(BASIS) -q \
	  --bandwidth $$(awk 'BEGIN { printf "%.17g", $(FIG_BW) * $(SPACING) }') \
	  --difference-vectors $@ -o $(OUT)/plot/dv.json
$(OUT)/plot/nearest.txt: $(OUT)/plot/dv.csv
	awk -F, '$$3 == "model" { print $$2; exit }' $< > $@
$(OUT)/plot/nearest-dmp.csv: $(OUT)/db.h5 $(OUT)/plot/nearest.txt
	$(CDMP_FIT) $(OUT)/db.h5 --demo $$(cat $(OUT)/plot/nearest.txt) -N $(BASIS) | \
	  $(CDMP_RUN) - --dt $$(awk 'BEGIN { printf "%.17g", 1 / $(RATE) }') --no-derivatives -o $@
$(OUT)/plot/dv-db.dat: $(OUT)/db.csv $(OUT)/plot/nearest-dmp.csv
	$(DIFFVEC) $^ > $@
$(OUT)/plot/dv-gen.dat: $(OUT)/plot/dv.csv
	awk -F, '$$3 == "model" { print "r(x)", $$5, $$7, $$8, $$9, sqrt($$7 * $$7 + $$8 * $$8 + $$9 * $$9) }' \
	  $< > $@
$(OUT)/plot/err.dat: $(OUT)/$(FIG_V)/rows.csv
	for q in $(QUERIES); do $(BLOCKS) -v cols=t,d_rad $(OUT)/$(FIG_V)/err-$$q.csv | sed "s/^trajectory/$$q/"; \
	  printf '\n\n'; done > $@

$(OUT)/fig2-quaternions.png: $(HERE)/fig2.gp $(OUT)/plot/db-q.dat $(OUT)/plot/gen-q.dat
	$(call plot,$<,$(basename $@),dir='$(OUT)/plot'; bw='$(FIG_BW)')
$(OUT)/fig3-difference-vectors.png: $(HERE)/fig3.gp $(OUT)/plot/dv-db.dat $(OUT)/plot/dv-gen.dat $(OUT)/plot/nearest.txt
	$(call plot,$<,$(basename $@),dir='$(OUT)/plot'; k='$(shell cat $(OUT)/plot/nearest.txt 2>/dev/null)'; \
	  q='$(FIG3_Q)'; s='$(call angle_of,$(FIG3_Q))')
$(OUT)/fig4-errors.png: $(HERE)/fig4.gp $(OUT)/plot/err.dat
	$(call plot,$<,$(basename $@),dir='$(OUT)/plot'; nq=$(words $(QUERIES)); bw='$(FIG_BW)'; \
	  e1='$(call angle_of,q00)'; e2='$(call angle_of,$(LAST_Q))')
$(OUT)/fig-methods.png: $(HERE)/fig-methods.gp $(OUT)/results.csv
	@mkdir -p $(OUT)/plot
	awk -F, -v f=$(FIG_BW) 'NR > 1 && $$2 == f { e[$$4, $$1] = $$7; a[$$4] = $$5; if (!($$4 in seen)) { seen[$$4]; o[++n] = $$4 } } \
	  END { print "# query angle constant linear naive"; for (i = 1; i <= n; i++) \
	  print o[i], a[o[i]], e[o[i], "constant"], e[o[i], "linear"], e[o[i], "naive"] }' $(OUT)/results.csv > $(OUT)/plot/methods.dat
	$(call plot,$<,$(basename $@),dir='$(OUT)/plot'; bw='$(FIG_BW)')

clean:
	rm -rf $(OUT)
