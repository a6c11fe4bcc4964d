{%- if !m.signal_indices.is_empty() %}
/* Indices of the named signals ([signals] of law.toml) in their arrays. */
{%- for s in m.signal_indices %}
#define {{ m.macro_prefix }}_{{ s.constant }} {{ s.index }} /* {{ s.label }} */
{%- endfor %}
{% endif %}