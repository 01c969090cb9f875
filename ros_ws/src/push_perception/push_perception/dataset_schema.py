"""The shape of what the learned models see, shared by the data generator and the models' users.

Crops are table-aligned binary masks centred at the VCOM before the push (`geometry.table_crop`);
a dataset sequence holds at most T_MAX pushes (docs/ARCHITECTURE.md, "Dataset").
"""
CROP_SIZE = 64               # pixels per side of a model crop
CROP_RESOLUTION = 0.003      # m per crop pixel (a 19.2 cm window)
T_MAX = 8                    # pushes per dataset sequence at most
