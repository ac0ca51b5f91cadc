# formats/: one subfolder per codec; geo first, everything else builds on its types.
swath_add_stage_folders(geo gnss route site mcap)
