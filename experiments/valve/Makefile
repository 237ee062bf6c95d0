# The valve-turning experiment (Kramberger et al. 2016, Sec. V-B, Figs. 6, 8, 9) on the synthetic
# stand-in of make-synthetic valve: 5 human-like demos (own durations, uneven speed, tremor, sensor
# noise) starting at valve angles -45 .. 45 degrees and ending in the same pose, generalized to new
# start angles and compared with the noise-free truth of each (make-synthetic valve --truth).
# Usage: make [-j2] [BIN=folder-of-tools] [OUT=build-folder] [variables below]
#   make table    the numbers only (results.csv, table.txt); make figures; make all (both)
# Errors are taken at equal phase: the generalized DMP is run with the truth's nominal duration
# (cdmp-run --tau), so timing (the generalized tau, listed apart) and shape are not mixed.

HERE := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
include $(HERE)/../common.mk

OUT ?= $(abspath $(HERE)/../../build/experiments/valve)
# ANGLES: start angles of the demos, degrees (make-synthetic valve --angles)
ANGLES ?= -45,-22.5,0,22.5,45
# QUERIES_DEG: the new start angles, degrees
QUERIES_DEG ?= -40 -30 -20 -10 0 5 25 35
# DURATION: s, nominal duration of a movement (the truths last this long)
DURATION ?= 3
# RATE: Hz, sampling rate of the demos
RATE ?= 500
# DT: s, step of the generalized rollouts; the truths are sampled at 1/DT
DT ?= 0.002
# INTEGRATOR: of the rollouts (cdmp-run, lwr-generalize --trajectory): rk4, or euler (Eq. 11)
INTEGRATOR ?= rk4
# SEED: seed of the human variation and the sensor noise
SEED ?= 20160101
# VARIATION: empty for human-like demos; --no-variation for nominal ones (sensor noise stays)
VARIATION ?=
# BASIS: Gaussian basis functions of every DMP
BASIS ?= 50
# BANDWIDTH: empty for lwr-generalize's default (2 x the median spacing of the demos' angles)
BANDWIDTH ?=
# FIG8_QUERY: index of the query whose difference vectors Fig. 8 shows (q01 = -30 deg)
FIG8_QUERY ?= 1
METHODS := constant linear naive

VALVE := valve --duration $(DURATION)
DB_OPTS := --angles=$(ANGLES) --rate $(RATE) --seed $(SEED) $(VARIATION)
TRUTH_RATE := $(shell awk 'BEGIN { printf "%.17g", 1 / $(DT) }')
QUERIES := $(shell awk 'BEGIN { n = split("$(QUERIES_DEG)", a, " "); for (i = 0; i < n; i++) printf "q%02d ", i }')
method_flags = $(if $(filter naive,$(1)),--method naive,--local-model $(1))
bw_flag = $(if $(BANDWIDTH),--bandwidth $(BANDWIDTH))
angle_of = $(shell awk -F, '$$1 == "$(1)" { print $$2 }' $(OUT)/queries.csv 2>/dev/null)

.PHONY: all table figures clean
all: table figures
table: $(OUT)/results.csv $(OUT)/table.txt
	@cat $(OUT)/table.txt
figures: $(foreach f,fig6-orientation fig8-difference-vectors fig9-positions fig-errors,$(OUT)/$(f).png)

$(OUT)/db.h5: $(TOOLS)
	@mkdir -p $(@D)
	$(MAKE_SYNTHETIC) $(VALVE) $(DB_OPTS) --query-table $(OUT)/db-queries.csv -o $@
$(OUT)/db.csv: $(OUT)/db.h5
	$(MAKE_SYNTHETIC) $(VALVE) $(DB_OPTS) -o $@
$(OUT)/db-queries.csv: $(OUT)/db.h5

$(OUT)/queries.csv: $(TOOLS)
	@mkdir -p $(@D)
	awk 'BEGIN { print "name,angle"; n = split("$(QUERIES_DEG)", a, " "); \
	  for (i = 1; i <= n; i++) printf "q%02d,%s\n", i - 1, a[i] }' > $@.tmp && mv $@.tmp $@

# The nearest demo of every query (Eq. 15; the first on a tie): query,demo
$(OUT)/nearest.csv: $(OUT)/queries.csv $(OUT)/db-queries.csv
	awk -F, '/^#/ || $$1 == "name" || $$1 == "demo" { next } FILENAME == ARGV[1] { q[++n] = $$1; s[n] = $$2; next } \
	  { d[++m] = $$1; a[m] = $$2 } \
	  END { for (i = 1; i <= n; i++) { best = ""; for (j = 1; j <= m; j++) { x = s[i] - a[j]; if (x < 0) x = -x; \
	  if (best == "" || x < bd) { best = d[j]; bd = x } } print q[i] "," best } }' $(OUT)/queries.csv $(OUT)/db-queries.csv > $@

# The noise-free truth of each query.
$(OUT)/truth/%.csv: $(OUT)/queries.csv
	@mkdir -p $(@D)
	$(MAKE_SYNTHETIC) $(VALVE) --rate $(TRUTH_RATE) --no-provenance --truth=$(call angle_of,$*) -o $@

# The demos' DMPs (for the nearest-demo baseline and the difference vectors).
$(OUT)/demos.json: $(OUT)/db.h5
	$(CDMP_FIT) $< -N $(BASIS) -o $@

# One method: its DMPs and rollouts for all queries; then per query the rollout at the truth's
# duration (equal phase) against the truth. Rows: method,query,angle_deg,nearest,tau_s,
# max_ori_rad,max_pos_m,start_ori_rad,start_pos_m,norm_dev (start: the error at t = 0). The baseline "nearest" is the nearest demo's DMP, stretched
# to the truth's duration likewise.
define method_rules
$(OUT)/$(1)/gen.json: $(OUT)/db.h5 $(OUT)/queries.csv
	@mkdir -p $$(@D)
	$(LWR_GENERALIZE) $(OUT)/db.h5 --queries $(OUT)/queries.csv $(call method_flags,$(1)) $(bw_flag) \
	  -N $(BASIS) --dt $(DT) --integrator $(INTEGRATOR) --trajectory $(OUT)/$(1)/gen.csv -o $$@ 2> $(OUT)/$(1)/bandwidth.txt || \
	  { cat $(OUT)/$(1)/bandwidth.txt >&2; exit 1; }
$(OUT)/$(1)/gen.csv: $(OUT)/$(1)/gen.json
endef
$(foreach m,$(METHODS),$(eval $(call method_rules,$(m))))

define rows_rules
$(OUT)/$(1)/rows.csv: $(2) $(OUT)/nearest.csv $(foreach q,$(QUERIES),$(OUT)/truth/$(q).csv)
	@set -e; d=$(OUT)/$(1); mkdir -p $$$$d; : > $$@.tmp; \
	for q in $(QUERIES); do \
	  k=$$$$(awk -F, -v q=$$$$q '$$$$1 == q { print $$$$2 }' $(OUT)/nearest.csv); \
	  if [ $(1) = nearest ]; then \
	    $(CDMP_RUN) $(OUT)/demos.json --demo $$$$k --tau $(DURATION) --dt $(DT) --integrator $(INTEGRATOR) --no-derivatives -o $$$$d/run-$$$$q.csv; tau=nan; \
	  else \
	    $(CDMP_RUN) $$$$d/gen.json --demo $$$$q --tau $(DURATION) --dt $(DT) --integrator $(INTEGRATOR) --no-derivatives -o $$$$d/run-$$$$q.csv; \
	    tau=$$$$($(COLMAX) -v col=t -v demo=$$$$q $$$$d/gen.csv | cut -d' ' -f1); \
	  fi; \
	  $(QUAT_DIFF) --no-provenance --per-sample $$$$d/err-$$$$q.csv $$$$d/run-$$$$q.csv $(OUT)/truth/$$$$q.csv >/dev/null; \
	  ori=$$$$($(COLMAX) -v col=d_rad $$$$d/err-$$$$q.csv | cut -d' ' -f1); \
	  pos=$$$$($(COLMAX) -v col=d_m $$$$d/err-$$$$q.csv | cut -d' ' -f1); \
	  start=$$$$(awk -F, '/^#/ { next } h++ == 1 { print $$$$2 "," $$$$3; exit }' $$$$d/err-$$$$q.csv); \
	  nd=$$$$($(COLMAX) -v col=t $$$$d/run-$$$$q.csv | cut -d' ' -f2); \
	  if [ $(1) != nearest ]; then nd2=$$$$($(COLMAX) -v col=t -v demo=$$$$q $$$$d/gen.csv | cut -d' ' -f2); \
	    nd=$$$$(awk -v a=$$$$nd -v b=$$$$nd2 'BEGIN { print (a > b ? a : b) }'); fi; \
	  echo "$(1),$$$$q,$$$$(awk -F, -v q=$$$$q '$$$$1 == q { print $$$$2 }' $(OUT)/queries.csv),$$$$k,$$$$tau,$$$$ori,$$$$pos,$$$$start,$$$$nd" >> $$@.tmp; \
	done; mv $$@.tmp $$@
endef
$(foreach m,$(METHODS),$(eval $(call rows_rules,$(m),$(OUT)/$(m)/gen.json)))
$(eval $(call rows_rules,nearest,$(OUT)/demos.json))

$(OUT)/results.csv: $(foreach m,$(METHODS) nearest,$(OUT)/$(m)/rows.csv)
	{ echo "method,query,angle_deg,nearest,tau_s,max_ori_rad,max_pos_m,start_ori_rad,start_pos_m,norm_dev"; cat $^; } > $@.tmp && mv $@.tmp $@
$(OUT)/table.txt: $(OUT)/results.csv $(HERE)/table.awk
	awk -F, -v bw="$$(cat $(OUT)/constant/bandwidth.txt)" -f $(HERE)/table.awk $< > $@.tmp && mv $@.tmp $@

# Figure data.
$(OUT)/plot/db.dat: $(OUT)/db.csv
	@mkdir -p $(@D)
	$(BLOCKS) -v cols=t,qw,qx,qy,qz,px,py,pz $< > $@
$(OUT)/plot/gen.dat: $(OUT)/constant/gen.csv
	@mkdir -p $(@D)
	$(BLOCKS) -v cols=t,qw,qx,qy,qz,px,py,pz $< > $@
$(OUT)/plot/truth.dat: $(foreach q,$(QUERIES),$(OUT)/truth/$(q).csv)
	@mkdir -p $(@D)
	for q in $(QUERIES); do $(BLOCKS) -v cols=t,qw,qx,qy,qz,px,py,pz $(OUT)/truth/$$q.csv; printf '\n\n'; done > $@
# Fig. 8: difference vectors to the nearest demo k of one query, each demo i at its own phases
# (k's DMP run with tau_i and demo i's time step), the generalized one at the query's tau.
FIG8_Q := $(word $(shell expr $(FIG8_QUERY) + 1),$(QUERIES))
$(OUT)/plot/dv-db.dat: $(OUT)/db.csv $(OUT)/demos.json $(OUT)/nearest.csv
	@mkdir -p $(@D)
	set -e; k=$$(awk -F, '$$1 == "$(FIG8_Q)" { print $$2 }' $(OUT)/nearest.csv); : > $@.tmp; \
	for i in $$(awk -F, '/^#/ || $$1 == "demo" { next } !s[$$1]++ { print $$1 }' $(OUT)/db.csv); do \
	  set -- $$(awk -F, -v d=$$i '$$1 == d { n++; t = $$2 } END { printf "%.17g %.17g", t, t / (n - 1) }' $(OUT)/db.csv); \
	  $(CDMP_RUN) $(OUT)/demos.json --demo $$k --tau $$1 --dt $$2 --no-derivatives -o $(OUT)/plot/k-at-$$i.csv; \
	  $(DIFFVEC) -v demo=$$i $(OUT)/db.csv $(OUT)/plot/k-at-$$i.csv >> $@.tmp; printf '\n\n' >> $@.tmp; \
	done; mv $@.tmp $@
$(OUT)/plot/dv-gen.dat: $(OUT)/constant/gen.csv $(OUT)/demos.json $(OUT)/nearest.csv
	@mkdir -p $(@D)
	set -e; k=$$(awk -F, '$$1 == "$(FIG8_Q)" { print $$2 }' $(OUT)/nearest.csv); \
	tau=$$($(COLMAX) -v col=t -v demo=$(FIG8_Q) $< | cut -d' ' -f1); \
	$(CDMP_RUN) $(OUT)/demos.json --demo $$k --tau $$tau --dt $(DT) --no-derivatives -o $(OUT)/plot/k-at-gen.csv; \
	$(DIFFVEC) -v demo=$(FIG8_Q) $< $(OUT)/plot/k-at-gen.csv > $@

$(OUT)/fig6-orientation.png: $(HERE)/fig6.gp $(OUT)/plot/db.dat $(OUT)/plot/gen.dat $(OUT)/plot/truth.dat
	$(call plot,$<,$(basename $@),dir='$(OUT)/plot')
$(OUT)/fig9-positions.png: $(HERE)/fig9.gp $(OUT)/plot/db.dat $(OUT)/plot/gen.dat $(OUT)/plot/truth.dat
	$(call plot,$<,$(basename $@),dir='$(OUT)/plot')
$(OUT)/fig8-difference-vectors.png: $(HERE)/fig8.gp $(OUT)/plot/dv-db.dat $(OUT)/plot/dv-gen.dat
	$(call plot,$<,$(basename $@),dir='$(OUT)/plot'; \
	  k='$(shell awk -F, '$$1 == "$(FIG8_Q)" { print $$2 }' $(OUT)/nearest.csv 2>/dev/null)'; s='$(call angle_of,$(FIG8_Q))')
$(OUT)/fig-errors.png: $(HERE)/fig-errors.gp $(OUT)/results.csv
	@mkdir -p $(OUT)/plot
	awk -F, 'NR > 1 { for (c = 0; c < 4; c++) v[$$2, $$1, c] = $$(6 + c) * (c % 2 ? 1000 : 1); a[$$2] = $$3; \
	  if (!($$2 in seen)) { seen[$$2]; q[++n] = $$2 } } \
	  END { split("constant linear naive nearest", m, " "); \
	  print "# query angle start_ori(constant linear naive nearest) start_pos_mm(...) max_ori(...) max_pos_mm(...)"; \
	  for (i = 1; i <= n; i++) { k = q[i]; line = k " " a[k]; \
	  for (c = 0; c < 4; c++) { cc = (c < 2) ? c + 2 : c - 2; for (j = 1; j <= 4; j++) line = line " " v[k, m[j], cc] } print line } }' \
	  $(OUT)/results.csv > $(OUT)/plot/errors.dat
	$(call plot,$<,$(basename $@),dir='$(OUT)/plot')

clean:
	rm -rf $(OUT)
