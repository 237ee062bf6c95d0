# Shared by the figure scripts: the terminal from fmt ('png' or 'svg') and out, and the colours.
# A script sets W and H (pixels) before loading this.
if (fmt eq 'svg') { set terminal svg size W,H dynamic enhanced font 'Sans,11' background rgb 'white' } \
else { set terminal pngcairo size W,H enhanced font 'Sans,10' }
set output out
blue = '#3060c0'; red = '#d01010'; green = '#10a020'
