{%- if m.operating_point.is_some() %}
    x_abs : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
{%- else %}
    x : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
{%- endif %}