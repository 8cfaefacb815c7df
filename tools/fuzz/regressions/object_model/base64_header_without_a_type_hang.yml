%YAML:1.
image_width: 324
imagee: €€€  ro   data: !!binary |ииииииииииииииииииииииииииииy54HAIA
