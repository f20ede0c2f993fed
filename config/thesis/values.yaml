# The thesis' numbers used in any comparison, transcribed once from the thesis text
# ("Dynamics and Control of a Multi-Tethered Aerostat Positioning System").
# Layout:  <table_or_figure>:  {caption: "...", values: {<row>: {<col>: {value, unit}}}}
# Units as printed in the thesis (mm, N, kg, Hz, deg, ...); every entry says its unit.
# Read through lar_sim_node.studies.thesis.thesis_value(table, "row.col").
{}
