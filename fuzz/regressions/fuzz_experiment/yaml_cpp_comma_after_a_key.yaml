experiment: x
,
