# Bash completion for hubot: commands, flags, type names, and the topics of a running graph.
#   source scripts/hubot-completion.bash     (or copy it to /etc/bash_completion.d/hubot)
_hubot() {
  local cur=${COMP_WORDS[COMP_CWORD]} out
  if out=$("${COMP_WORDS[0]}" __complete "${COMP_WORDS[@]:1:COMP_CWORD}" 2>/dev/null); then
    mapfile -t COMPREPLY <<< "$out"
    [[ -z $out ]] && COMPREPLY=()
  else
    mapfile -t COMPREPLY < <(compgen -f -- "$cur")
  fi
}
complete -o filenames -F _hubot hubot
