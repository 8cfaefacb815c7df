%YAML:1.
i: яro   data: !!binary |ииииииииииииииииииииииииииииy54HAIA
