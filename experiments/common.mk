# Shared by the experiment Makefiles: where the tools are, and the small awk helpers that turn the
# tools' CSV into gnuplot blocks and rotation-difference vectors.
#   BIN     folder holding the cdmp tools; empty (the default) takes them from PATH
#   GNUPLOT the gnuplot command
BIN ?=
GNUPLOT ?= gnuplot
tool = $(if $(BIN),$(BIN)/)$(1)
# The tools' executables when BIN names their folder: a prerequisite of each experiment's first
# outputs, so that rebuilt tools make everything again (tools from PATH are not tracked).
TOOLS = $(if $(BIN),$(wildcard $(addprefix $(BIN)/,make-synthetic cdmp-fit cdmp-run lwr-generalize \
  quat-diff cdmp-plot)))
MAKE_SYNTHETIC = $(call tool,make-synthetic)
CDMP_FIT = $(call tool,cdmp-fit)
CDMP_RUN = $(call tool,cdmp-run)
LWR_GENERALIZE = $(call tool,lwr-generalize)
QUAT_DIFF = $(call tool,quat-diff)
CDMP_PLOT = $(call tool,cdmp-plot)

EXPERIMENTS_DIR := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
AWK_LIB := $(EXPERIMENTS_DIR)/lib
# blocks: CSV (columns found by name) -> whitespace table for gnuplot, one block per demo.
BLOCKS = awk -F, -f $(AWK_LIB)/blocks.awk
# diffvec: r = log(q_A * conj(q_B)) (the paper's half-angle log, Eq. 19), A and B paired by sample.
DIFFVEC = awk -F, -f $(AWK_LIB)/diffvec.awk
# colmax: largest value of one named column, and the largest | |q| - 1 | if q columns are present.
COLMAX = awk -F, -f $(AWK_LIB)/colmax.awk

# gnuplot: one script, two terminals. $(call plot,script,output-stem,extra -e assignments)
plot = $(GNUPLOT) -e "lib='$(AWK_LIB)'; fmt='png'; out='$(2).png'; $(3)" $(1) && \
       $(GNUPLOT) -e "lib='$(AWK_LIB)'; fmt='svg'; out='$(2).svg'; $(3)" $(1)
