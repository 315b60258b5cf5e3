output_dir: ${hydra:runtime.output_dir}
data_dir: ${oc.env:DATADIR,data}
